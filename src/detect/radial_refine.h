#pragma once
// Sub-pixel refinement of a circle from radial edge profiles (internal to
// src/detect): rays from the centre, the peak of the radial derivative, the
// edge model's placement, and the robust circle fit (sphere_detector.h says
// how they combine).

#include <Eigen/Core>
#include <cmath>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "ctfit/detect/edge_model.h"
#include "ctfit/detect/sphere_detector.h"
#include "luminance_maps.h"

namespace ctfit::detect_internal {

// The total blur of a sampled profile: the smoothing, a pixel's footprint
// (variance 1/12 in any direction) and bilinear interpolation (about 1/6).
inline const double kProfileSigma =
    std::sqrt(kSmoothingSigma * kSmoothingSigma + 1.0 / 12 + 1.0 / 6);

struct EdgeScan {
  std::vector<Eigen::Vector2d> points;
  int rays = 0;
  int rays_with_edge = 0;  // rays whose strongest edge passed (points may hold more per ray)
  double noise = 0.0;      // median |radial derivative| away from the edges
};

// What one radial search looks for.
struct RadialSearch {
  double band_px = 0.0;  // edges are sought within +-band_px of the circle's radius
  // The radial derivative's noise level; <= 0: measured beyond each ray's edge
  // (on the background). A narrow band has too few such samples, so later
  // searches pass on the first one's.
  double noise = 0.0;
  // Given, each edge is placed by fitting this model to `model_image`'s
  // profile around the derivative's peak (which rays carry an edge is still
  // decided on the searched image).
  const EdgeModel* model = nullptr;
  const cv::Mat1f* model_image = nullptr;
  int peaks_per_ray = 1;  // > 1: also the next strongest local maxima, for a consensus fit
};

// Sub-pixel silhouette points along rays from the circle's centre, on the
// smoothed luminance `smooth`. Each ray's edge is the peak of the radial
// derivative, refined by a parabola and then, given a model, by the model.
EdgeScan RadialEdges(const cv::Mat1f& smooth, const Circle& c, const RadialSearch& search);
// Where a distant light leaves part of a sphere's rim unlit, the strongest
// edge on a ray across that part may be the terminator (n.l = 0, where the
// shading meets the unlit side), not the rim: on a dark backdrop the rim
// itself shows no edge there. Given the light (unit, toward it, camera frame;
// light_estimate.h), an edge point is the terminator's when it lies nearer
// the terminator predicted on its ray than the circle, and the two are at
// least kTerminatorMinGapPx apart (closer, an edge at either is within that
// of the rim, and telling them apart would trim the rim's inward scatter).
inline constexpr double kTerminatorMinGapPx = 0.5;
bool OnTerminator(const Circle& c, const Eigen::Vector3d& light, const Eigen::Vector2d& point);

std::optional<DetectedSphere> Refine(const cv::Mat1f& search,
                                     const cv::Mat1f& smooth,
                                     const Circle& guess,
                                     std::vector<double> bands,
                                     const EdgeModel* model,
                                     int first_peaks = 1,
                                     double min_first_support = 0.0,
                                     const Eigen::Vector3d* light = nullptr);
std::vector<double> CoarseBands(double radius);
// Refine without a model through CoarseBands on levels.Level(1). A circle of
// more than kLevelRadiusPx is refined so first on the level that brings it
// to at most that radius, then in two narrow searches on Level(1): the wide
// searches' cost grows with the radius squared (rays and band both scale
// with it), and a level's circle is good to a fraction of its pixel.
inline constexpr double kLevelRadiusPx = 128.0;
std::optional<DetectedSphere> RefineOnLevels(SearchLevels& levels,
                                             const Circle& guess,
                                             int first_peaks,
                                             double min_first_support);
const EdgeModel& ProfileEdgeModel();

}  // namespace ctfit::detect_internal
