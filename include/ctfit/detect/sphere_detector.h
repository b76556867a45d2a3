#pragma once
// Finding spheres in an image, to sub-pixel accuracy.
//
// Candidates: segmentation (Otsu) and a gradient Hough transform (OpenCV's
// HOUGH_GRADIENT method, the strongest centres only) on an 8-bit tone-mapped
// working copy, downscaled so its longer side is at most
// DetectOptions::hough_max_side, Hough one octave of radius at a time on
// copies shrunk further for the larger octaves (src/detect/proposals.h).
// Large candidates are refined first on coarser copies (radial_refine.h).
// Refinement: along rays
// from the candidate centre, the sub-pixel peak of the radial derivative of the
// (lightly smoothed) log luminance marks the silhouette, and at full resolution
// a fit of the edge model (edge_model.h) to the linear luminance places it;
// rays without contrast (the unlit side against a dark background) give no
// point. Where the light leaves part of the rim unlit, the edges of its
// terminator are told from the rim's and dropped (radial_refine.h,
// OnTerminator; the light from the shading, light_estimate.h). A robust
// geometric circle fit (circle_fit.h) of the points, repeated
// from the refined centre, gives the circle. Candidates are scored by edge
// support (the share of rays whose edge lies on the circle) and fit residual;
// poorly supported ones are rejected, and a circle that duplicates or lies
// inside a better one is dropped (spheres do not nest), unless the better
// one fails at full resolution: then up to two such circles are tried in its
// place. What survives must
// pass the shading test (sphere_evidence.h): its confidence is the evidence
// that the disc is shaded like a sphere rather than flat, and candidates
// below DetectOptions::min_confidence are not reported, nor the one with
// less evidence of two circles that overlap deeply. OpenCV stays behind
// this interface.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "ctfit/detect/sphere_evidence.h"
#include "ctfit/geometry/sphere.h"
#include "ctfit/image/image.h"

namespace ctfit {

// Between the flat and dished discs of ordinary photographs (faces, cells,
// craters, coins: at most 0.29) and the spheres of the test captures
// (DiLiGenT, UW grey and chrome: at least 0.72; back-lit renders about 0.37);
// docs/conventions.md has the measurements.
inline constexpr double kDefaultMinConfidence = 0.33;

struct DetectOptions {
  double min_radius_px = 0.0;  // 0: 2% of the shorter image side, at least 8 px
  double max_radius_px = 0.0;  // 0: 60% of the shorter image side
  int max_spheres = 16;
  // Longer side of the copy Hough and the first refinement run on: Hough's
  // cost grows with pixels times the radius range, and the refinement at full
  // resolution only needs a start within a few copy pixels.
  int hough_max_side = 480;
  double min_support = 0.3;  // share of rays with an edge on the circle
  double max_residual_px = 1.0;
  // The same for every sphere after the best one, unless its shading test
  // gives at least min_confidence_extra: a sphere lit from the side against
  // a dark backdrop loses its rim along the terminator, which raises its
  // circle's residual, while its shading leaves no doubt (a grey reference
  // ball beside a darker glossy one).
  double min_support_extra = 0.5;
  double max_residual_extra_px = 0.75;
  double min_confidence_extra = 0.8;
  // A circle whose rim shows on fewer than min_clean_support of its rays must
  // fit it within max_weak_residual_px. A sphere on black without ambient
  // light, cut by the picture's border on its lit side, shows a lune bounded
  // by a short arc of its rim and its terminator; a smaller circle through
  // both gathered 30-38% support at 0.51-0.97 px (renders, r 60). No sphere
  // of the real captures (DiLiGenT, UW) shows under 40%; the nearest, the UW
  // chrome ball at 40% and 45%, fit within 0.32 and 0.37 px
  // (docs/conventions.md, Detection).
  double min_clean_support = 0.4;
  double max_weak_residual_px = 0.5;
  // Candidates whose shading test (sphere_evidence.h) gives less are not
  // spheres; kDefaultMinConfidence is chosen from data (docs/conventions.md).
  double min_confidence = kDefaultMinConfidence;

  void Check() const;  // throws std::invalid_argument
};

struct DetectedSphere {
  Circle circle;
  double score = 0.0;  // support / (1 + residual_px), in (0, 1]
  // The shading test's confidence that this is a sphere, in [0, 1]
  // (sphere_evidence.h); 0 where it was not computed (SphereFromMask sees no
  // photograph: callers with one call SphereShadingEvidence).
  double confidence = 0.0;
  int edge_points = 0;       // edge points on the circle (inliers of the fit)
  int rays = 0;              // rays cast
  double residual_px = 0.0;  // RMS distance of the edge points to the circle
  // Covariance of (cx, cy, r), px^2: the edge fit's own (circle_fit.h) plus
  // kDetectionFloorPx^2 on the diagonal for what scatter does not show.
  Eigen::Matrix3d circle_covariance = Eigen::Matrix3d::Zero();
};

// The detector's systematic error, px, per coordinate: the edge scatter does
// not show a bias common to every ray (shading falling off toward the rim, an
// unlit side against a dark backdrop). Float renders are found to about 0.01
// px, but noisy 8-bit renders of small spheres can be off by more than 0.1 px,
// mostly in the radius. Fits estimate the circle with the material
// (fit_material.h), so a generous floor costs little where the pixels see the
// circle well.
inline constexpr double kDetectionFloorPx = 0.1;

// Where detection's time went, seconds of wall clock per phase (printed by
// bench/detect_bench).
struct DetectTimings {
  double tables_s = 0.0;     // the edge model's tables (built at a process's first use)
  double proposals_s = 0.0;  // working copy, segmentation and Hough
  double coarse_s = 0.0;     // refining the proposals on the working copy
  double refine_s = 0.0;     // refining the survivors at full resolution
  double shading_s = 0.0;    // the shading test (sphere_evidence.h)
};

// Every sphere found whose confidence reaches options.min_confidence, most
// confident first; empty if none. `timings`, if given, receives the phases'
// times (summed over the second pass, where there is one).
std::vector<DetectedSphere> DetectSpheres(const Image& image,
                                          const DetectOptions& options = {},
                                          DetectTimings* timings = nullptr);

// Refines a rough circle (within ~15% of the radius) against `image`; the
// result carries its confidence, whatever its value.
std::optional<DetectedSphere> RefineSphere(const Image& image, const Circle& guess);

// The circle whose disc a mask image marks (values > 0.5 of the format's
// range are inside): its largest region's centroid and area give a start,
// then the same sub-pixel refinement runs on the mask. Throws
// std::runtime_error naming `mask.path` if no circle-like region is found.
DetectedSphere SphereFromMask(const Image& mask);

}  // namespace ctfit
