// A sphere's rim placed again under the light of its own shading
// (rim_under_light.h).
#include "rim_under_light.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

#include "ctfit/detect/circle_fit.h"
#include "ctfit/util/median.h"

namespace ctfit::detect_internal {
namespace {

// Whether c has an unlit rim at all, and the contrast of its unlit rims over
// the shading's amplitude (nothing where too little backdrop is in the
// picture to tell).
struct UnlitContrast {
  bool any_unlit = false;
  std::optional<double> share;
};

UnlitContrast MeasureUnlitContrast(const cv::Mat1f& smooth,
                                   const Circle& c,
                                   const LambertShading& shading) {
  constexpr int kBackdropRays = 90;
  UnlitContrast out;
  std::vector<double> backdrop;
  for (int k = 0; k < kBackdropRays; ++k) {
    const double a = RayAngle(k, kBackdropRays);
    const Eigen::Vector2d u(std::cos(a), std::sin(a));
    const Eigen::Vector2d rim = Eigen::Vector2d(c.cx_px, c.cy_px) + c.radius_px * u;
    if (TerminatorGapPx(c, shading.direction, rim) <= 0) continue;
    out.any_unlit = true;
    const Eigen::Vector2d beyond = rim + kBackdropOffsetPx * u;
    if (beyond.x() >= 0.5 && beyond.y() >= 0.5 && beyond.x() <= smooth.cols - 0.5 &&
        beyond.y() <= smooth.rows - 0.5)
      backdrop.push_back(Bilinear(smooth, beyond.x(), beyond.y()));
  }
  if (int(backdrop.size()) >= kMinBackdropSamples)
    out.share = std::abs(Median(backdrop) - shading.terminator) / shading.amplitude;
  return out;
}

std::optional<DetectedSphere> PlaceOnce(const cv::Mat1f& search,
                                        const cv::Mat1f& smooth,
                                        const Circle& c,
                                        const Eigen::Vector3d& light,
                                        double noise,
                                        bool unlit_rims) {
  RadialSearch placement{kUnderLightBandPx, noise, &ProfileEdgeModel(), &smooth, 1, &light};
  placement.unlit_rims = unlit_rims;
  EdgeScan scan = RadialEdges(search, c, placement);
  // Where an unlit rim shows no step (its backdrop as dark as its band), the
  // model may take the terminator's kink for one.
  DropTerminatorEdges(c, light, /*consensus=*/false, &scan);
  const auto fit = FitCircleRobust(scan.points, c, /*consensus=*/false);
  if (!fit || !std::isfinite(fit->circle.cx_px) ||
      std::hypot(fit->circle.cx_px - c.cx_px, fit->circle.cy_px - c.cy_px) > kUnderLightBandPx ||
      std::abs(fit->circle.radius_px - c.radius_px) > kUnderLightBandPx)
    return std::nullopt;
  return FromFit(*fit, scan.rays);
}

// PlaceOnce repeated from each pass's circle; each pass keeps within the
// band of its own start (PlaceOnce), and the passes together within the band
// of `c`.
std::optional<DetectedSphere> Settle(const cv::Mat1f& search,
                                     const cv::Mat1f& smooth,
                                     const Circle& c,
                                     const Eigen::Vector3d& light,
                                     double noise,
                                     bool unlit_rims) {
  std::optional<DetectedSphere> placed;
  Circle from = c;
  for (int pass = 0; pass < kUnderLightPasses; ++pass) {
    const auto next = PlaceOnce(search, smooth, from, light, noise, unlit_rims);
    if (!next ||
        std::hypot(next->circle.cx_px - c.cx_px, next->circle.cy_px - c.cy_px) > kUnderLightBandPx)
      break;
    placed = next;
    const double moved = std::max({std::abs(next->circle.cx_px - from.cx_px),
                                   std::abs(next->circle.cy_px - from.cy_px),
                                   std::abs(next->circle.radius_px - from.radius_px)});
    from = next->circle;
    if (moved < kUnderLightSettledPx) break;
  }
  return placed;
}

// The squared Mahalanobis distance of a from b under b's covariance (NaN
// where that is not finite).
double SquaredDistance(const DetectedSphere& a, const DetectedSphere& b) {
  const Eigen::Vector3d d(a.circle.cx_px - b.circle.cx_px,
                          a.circle.cy_px - b.circle.cy_px,
                          a.circle.radius_px - b.circle.radius_px);
  if (!b.circle_covariance.allFinite()) return NAN;
  return d.dot(b.circle_covariance.ldlt().solve(d));
}

}  // namespace

std::optional<DetectedSphere> PlaceUnderLight(const cv::Mat1f& search,
                                              const cv::Mat1f& smooth,
                                              const Circle& c,
                                              const LambertShading& shading,
                                              double noise,
                                              const BetterShading& better) {
  const UnlitContrast contrast = MeasureUnlitContrast(smooth, c, shading);
  const bool unlit_rims =
      contrast.any_unlit && (!contrast.share || *contrast.share >= kMinUnlitContrastShare);
  const auto placed = Settle(search, smooth, c, shading.direction, noise, unlit_rims);
  const bool marginal =
      unlit_rims && (!contrast.share || *contrast.share < kMarginalUnlitContrastShare);
  if (!placed || !marginal) return placed;
  const auto lit_only = Settle(search, smooth, c, shading.direction, noise, /*unlit_rims=*/false);
  if (lit_only && SquaredDistance(*placed, *lit_only) > kMaxUnlitDisagreement &&
      better(lit_only->circle, placed->circle))
    return lit_only;
  return placed;
}

}  // namespace ctfit::detect_internal
