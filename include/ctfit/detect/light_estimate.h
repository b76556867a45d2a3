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

}  // namespace ctfit
