#pragma once
// A light direction from a picture of a (not mirror) sphere: the start for
// fitting the light with the material (--fit-light).
//
// Two cues:
//   - the diffuse shading: over the lit pixels, luminance ~ a + b.n with
//     b = kd |Is| l (Lambert), so l = b / |b|. The fit is repeated on the
//     pixels with n.l > 0.15 under the current estimate, because below the
//     terminator the shading is flat (the clamp max(n.l, 0)) and would bias b;
//     the brightest 1% are left out, as the specular highlight is not Lambert.
//   - the specular highlight: at its peak n = h = normalize(l + v), so
//     l = 2 (n.v) n - v (highlight.h). Used when a highlight stands clearly
//     above what the diffuse fit predicts there; on a matte sphere the
//     brightest spot is the diffuse peak n = l, and the mirror rule would
//     double its angle.

#include <Eigen/Core>
#include <optional>
#include <string>

#include "ctfit/geometry/sphere.h"
#include "ctfit/image/image.h"

namespace ctfit {

struct LightEstimate {
  Eigen::Vector3d direction{0.0, 0.0, 1.0};  // unit, toward the light, camera frame
  std::string source;                        // "highlight", "shading", or "none" (no usable pixels)
  Eigen::Vector3d from_shading{0.0, 0.0, 1.0};
};

LightEstimate EstimateLightDirection(const Image& image, const Circle& circle);

// The diffuse cue alone (LightEstimate::from_shading), on about
// kShadingLightPixels of the disc: the light whose terminator (n.l = 0) the
// detector tells from the rim. Nothing where the disc is not Lambert-shaded:
// where the lit pixels' residuals spread (robust sigma) by more than
// kMaxShadingSpread of the shading's amplitude |b|, or |b| is less than
// kMinShadingShare of the disc's mean luminance. Measured: DiLiGenT's ball
// 0.007-0.014, UW grey 0.05-0.08, UW chrome 0.46 or more (a mirror shows its
// surroundings), renders of plastic below 0.01.
inline constexpr int kShadingLightPixels = 4000;
inline constexpr double kMaxShadingSpread = 0.2;
inline constexpr double kMinShadingShare = 0.05;
std::optional<Eigen::Vector3d> ShadingLightDirection(const Image& image, const Circle& circle);

// The same fit's whole shading, luminance ~ terminator + amplitude (n.l) on
// the lit side: `terminator` the level where n.l = 0 (the ambient light, on
// which the unlit side stays), `amplitude` = |b|, luminance units.
struct LambertShading {
  Eigen::Vector3d direction{0.0, 0.0, 1.0};
  double terminator = 0.0, amplitude = 0.0;
};
std::optional<LambertShading> ShadingLambert(const Image& image, const Circle& circle);

// How well two circles' normals explain the same shading: least-squares fits
// luminance ~ a + b.n on one set of pixels, on a grid of about
// kShadingLightPixels anchored to the image, within 0.95 of both radii,
// unsaturated, lit under `light` (unit, toward it) on both circles' normals
// (n.l > 0.15), the highlight left out of both alike (the brightest 1%, and
// the pixels both fits put more than 4 robust sigmas above their
// predictions). One set, since fits that each picked their own pixels and
// outliers could trim a wrong circle's worst residuals. The same pixels
// whichever circle comes first. Nothing where fewer than 16 pixels qualify
// or a fit is degenerate.
struct LambertComparison {
  double first_rms = 0.0, second_rms = 0.0;  // luminance units
  // The mean of the pixels' paired differences of squared residuals (first's
  // less second's) over its standard error: negative where the first circle
  // explains the shading better. Neighbouring pixels' residuals are
  // correlated, so it overstates the significance: a screen, not a test.
  double z = 0.0;
};
std::optional<LambertComparison> CompareLambertFits(const Image& image,
                                                    const Circle& first,
                                                    const Circle& second,
                                                    const Eigen::Vector3d& light);

}  // namespace ctfit
