#pragma once
// Renders a sphere of a Cook-Torrance material under one directional light, as
// an orthographic camera sees it (conventions in docs/conventions.md). It is
// the reference for round-trip tests: it evaluates the same templates the
// fitter's residuals do (brdf/cook_torrance.h) with T = double.

#include <Eigen/Core>
#include <cstdint>

#include "ctfit/geometry/sphere.h"
#include "ctfit/image/image.h"
#include "ctfit/material/material.h"

namespace ctfit {

struct RenderOptions {
  int width = 256;
  int height = 256;
  Circle circle{128.0, 128.0, 102.4};
  Eigen::Vector3d light{0.3, 0.4, 1.0};            // toward the light; normalised here
  Eigen::Vector3d light_intensity{1.0, 1.0, 1.0};  // Is per channel
  Eigen::Vector3d background{0.0, 0.0, 0.0};       // linear value off the sphere
  // Samples per pixel side for pixels wholly inside the sphere: 1 takes the
  // pixel centre (what the fitter's centre-sampled model predicts exactly).
  int supersamples = 1;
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
