#pragma once
// A refined circle's rim placed again under the light of its own shading
// (internal to src/detect; docs/conventions.md, Detection, "The rim under the
// light" and "An unlit level taken from a wrong circle").

#include <functional>
#include <opencv2/core.hpp>
#include <optional>

#include "ctfit/detect/light_estimate.h"
#include "ctfit/detect/sphere_detector.h"
#include "radial_refine.h"

namespace ctfit::detect_internal {

// The placement searches kUnderLightBandPx around `c` with the light
// (RadialSearch::light), `noise` the refinement's (Refine's noise_out). Only
// for a circle already accepted as a sphere: with every ray's edge sought
// over the band, a circle on texture would find a tidier rim than it has.
// Repeated from each pass's circle (at most kUnderLightPasses, until it moves
// less than kUnderLightSettledPx): which rays are unlit, their terminators and
// the model's windows all follow the circle. Nothing if the first pass's fit
// fails or leaves the band.
inline constexpr double kUnderLightBandPx = 2.0;
inline constexpr int kUnderLightPasses = 4;
inline constexpr double kUnderLightSettledPx = 0.02;

// The unlit rims (RadialSearch::unlit_rims) count only where the backdrop
// kBackdropOffsetPx beyond them differs from the unlit side's level (the
// shading's at its terminator, LambertShading::terminator) by
// kMinUnlitContrastShare of the shading's amplitude: a black backdrop without
// ambient light shows no unlit rim, and the model would take the terminator's
// kink for one. Judged once, on `c`, from the median of the backdrop samples
// that lie in the picture; fewer than kMinBackdropSamples leave it unknown:
// the unlit rims are then used, and checked as a marginal contrast is.
inline constexpr double kBackdropOffsetPx = 3.0;
inline constexpr double kMinUnlitContrastShare = 0.01;
inline constexpr int kMinBackdropSamples = 5;

// The unlit side's level is extrapolated from the lit side, and a circle a
// few tenths of a pixel off tilts it: at r 20 under light near the view the
// contrast measured so spread by 2-4% of the amplitude (black, no ambient
// light, no step at all: up to 2.2%; black with ambient 0.01, a 2.4% step:
// 0.1-4.7%; dim, a 7% step: 3.3-11%), and where no step is there the model
// takes the terminator's kink for the rim. So a placement that used unlit
// rims of a contrast below kMarginalUnlitContrastShare (or unknown) is
// settled again from the lit rim alone: where the two circles differ by more
// than kMaxUnlitDisagreement in squared Mahalanobis distance under the lit
// rim's covariance (which holds kDetectionFloorPx, so the check cannot fire
// for differences under about 0.3 px; a covariance that is not finite keeps
// the first placement), the one whose normals explain the shading clearly
// better (`better`) is taken. Above that contrast the unlit rims are
// trusted: on a bright backdrop the lit rim alone is no check, since its
// arc's ends are rims as dark as the backdrop and a half circle is set
// mostly by its ends (and at 5% the check took the lit rim's circle on the
// dim backdrop, 0.24-0.25 px off, where the unlit rims had it within 0.13 px).
inline constexpr double kMarginalUnlitContrastShare = 0.03;
inline constexpr double kMaxUnlitDisagreement = 9.0;

// True where circle a's normals explain the picture's shading clearly better
// than b's (the circles in the placement's coordinates): in the detector,
// CompareLambertFits' z below -kMinShadingPreferenceZ.
using BetterShading = std::function<bool(const Circle& a, const Circle& b)>;
inline constexpr double kMinShadingPreferenceZ = 3.0;

std::optional<DetectedSphere> PlaceUnderLight(const cv::Mat1f& search,
                                              const cv::Mat1f& smooth,
                                              const Circle& c,
                                              const LambertShading& shading,
                                              double noise,
                                              const BetterShading& better);

}  // namespace ctfit::detect_internal
