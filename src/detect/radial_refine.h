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

#include "ctfit/detect/circle_fit.h"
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
  // Given with a model: the light (unit, toward it, camera frame; from the
  // candidate's shading, light_estimate.h). Then, where the derivative's
  // strongest peak may not be the rim, the edge is placed by the model alone,
  // sought over the whole band around the circle:
  //   - on a rim the light leaves unlit with the terminator
  //     kTerminatorModelMinGapPx to kTerminatorModelMaxGapPx inside (the peak
  //     may be the shading's fall into the flat band), with the band
  //     (EdgeModel::LocateUnlitEdge);
  //   - on a lit rim darker than the backdrop (the peak may be where the
  //     shading falls to the backdrop's level), with the lit model.
  // Such an edge counts where its RimZ reaches kMinRimZ and its derivative
  // passes KeepStrongEdges. Elsewhere the model places the strongest peak,
  // as without the light.
  const Eigen::Vector3d* light = nullptr;
  // False: the rays whose rim the light leaves unlit offer no edge (where
  // those rims show no step, or for the lit rim alone: rim_under_light.h).
  bool unlit_rims = true;
};
// The model's window: samples within this of its centre, px.
inline constexpr double kModelWindowPx = 4.0;
// Beyond the model's window the kink lies outside it; a band
// narrower than kTerminatorModelMinGapPx is lost in the blur (and a light
// estimated a few degrees off frontal would make the lit rim's rays unlit).
inline constexpr double kTerminatorModelMinGapPx = 0.25;
inline constexpr double kTerminatorModelMaxGapPx = 4.0;

// EdgeModel::RimZ's residuals come from a short window of correlated
// samples and a search that picks the best position, so it is not a
// significance level (on noise alone it reaches 10-16; KeepStrongEdges'
// threshold on the derivative, measured on the backdrop, judges noise). It
// screens out rays without a step: an unlit rim on a backdrop as dark as its
// band gives 1-5 (34 of 34 such rays of a render at r 48, l_z 0.9), a dim
// backdrop's 0.02 step 5 to over 20.
inline constexpr double kMinRimZ = 5.0;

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
                                     const Eigen::Vector3d* light = nullptr,
                                     double* noise_out = nullptr);
// Shared with rim_under_light.cc.
// (x, y) in image coordinates, pixel centres at +0.5; clamped at the border.
double Bilinear(const cv::Mat1f& m, double x, double y);
// Ray k of `rays`, radians: the rays are spread evenly, half a step off 0.
double RayAngle(int k, int rays);
// The distance, px, from the circle to the terminator on the ray through
// `point` (0 where the rim there is lit, or the light is behind the sphere).
double TerminatorGapPx(const Circle& c, const Eigen::Vector3d& light, const Eigen::Vector2d& point);
// A circle fit as a detection: its covariance with kDetectionFloorPx, support
// over `rays`.
DetectedSphere FromFit(const CircleFit& fit, int rays);
// Drops the terminator's edges (OnTerminator), judged against the circle of
// the lit rim alone: a circle through both the rim and a terminator near it
// lies between them, and would take the terminator's edges for the rim's.
void DropTerminatorEdges(const Circle& c,
                         const Eigen::Vector3d& light,
                         bool consensus,
                         EdgeScan* scan);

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
