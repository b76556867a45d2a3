#pragma once
// Renders a sphere of a Cook-Torrance material under one directional light, as
// an orthographic camera sees it (conventions in docs/conventions.md). It is
// the reference for round-trip tests: it evaluates the same templates the
// fitter's residuals do (brdf/cook_torrance.h) with T = double.

#include <Eigen/Core>
#include <cstdint>
#include <string>

#include "ctfit/geometry/sphere.h"
#include "ctfit/image/image.h"
#include "ctfit/material/material.h"

namespace ctfit {

// What lies behind the sphere, for testing detection on the backgrounds real
// photographs have. All values are linear and multiply `background` (flat).
enum class Backdrop {
  kFlat,      // `background` everywhere
  kGradient,  // a horizontal ramp from 0.05 to 0.6
  kNoise,     // smooth random texture in [0.05, 0.5] (16 px cells, seeded)
  kBright,    // 0.95, brighter than most spheres
  kFloor,     // dark wall (`background`) above, a lit floor (0.25 .. 0.45) below
              // a horizon at cy + 0.5 r that the sphere stands on
};
const char* BackdropName(Backdrop b);
Backdrop ParseBackdrop(const std::string& name);  // throws std::invalid_argument

struct RenderOptions {
  int width = 256;
  int height = 256;
  Circle circle{128.0, 128.0, 102.4};
  Eigen::Vector3d light{0.3, 0.4, 1.0};            // toward the light; normalized here
  Eigen::Vector3d light_intensity{1.0, 1.0, 1.0};  // Is per channel
  Eigen::Vector3d background{0.0, 0.0, 0.0};       // linear value off the sphere
  Backdrop backdrop = Backdrop::kFlat;
  // Samples per pixel side for pixels wholly inside the sphere, like a
  // camera's pixel area (and ../shared/peers/render_sphere.py's default); 1
  // takes the pixel centre. The fitter predicts a 4 x 4 mean where it matters.
  int supersamples = 4;
  // Samples per pixel side for pixels the silhouette crosses, so the edge is
  // anti-aliased like a camera's.
  int edge_supersamples = 8;
  double noise_sigma = 0.0;  // Gaussian noise added to every channel, linear units
  uint64_t seed = 1;

  // Throws std::invalid_argument naming the option that is out of range.
  void Check() const;
};

// A linear float image; nothing is clamped (the writer encodes and clamps).
Image RenderSphere(const Material& material, const RenderOptions& options);

}  // namespace ctfit
