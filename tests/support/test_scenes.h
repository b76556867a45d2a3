#pragma once
// Shared helpers for tests that render a sphere and fit it back.

#include <unistd.h>

#include <filesystem>
#include <memory>
#include <string>

#include "ctfit/fit/observation.h"
#include "ctfit/fit/pixel_samples.h"
#include "ctfit/image/image_io.h"
#include "ctfit/render/render_sphere.h"

namespace ctfit::testing {

inline std::string TempPath(const std::string& name) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("ctfit_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

inline Material MakeMaterial(double m,
                             double eta,
                             double ks,
                             Eigen::Vector3d kd,
                             Eigen::Vector3d ambient = {0.01, 0.015, 0.02},
                             FresnelAngle angle = FresnelAngle::kIncidence) {
  Material mat = Material::Plastic(m, eta, ks, kd, ambient);
  mat.fresnel_angle = angle;
  return mat;
}

// A square render of `size` px with the sphere near its centre (radius 0.4
// size, off the pixel grid) under `light`, one sample per pixel centre (so
// centre-sampled fits are exact).
inline RenderOptions CentreSampledScene(const Eigen::Vector3d& light, int size = 160) {
  RenderOptions o;
  o.supersamples = 1;
  o.width = o.height = size;
  o.circle = {size / 2.0 + 0.3, size / 2.0 - 0.2, 0.4 * size};
  o.light = light;
  return o;
}

// Renders in memory and wraps the result as an observation.
inline Observation RenderObservation(const Material& material, const RenderOptions& options) {
  Observation o;
  o.image = std::make_shared<Image>(RenderSphere(material, options));
  o.sphere = options.circle;
  o.light = options.light;
  o.label = "render";
  return o;
}

// The selected pixels of a small render (48 px, sphere radius 20, one sample
// per pixel centre) under `light`: the residual tests' input.
inline PixelSamples SmallSphereSamples(const Material& truth, const Eigen::Vector3d& light) {
  RenderOptions o;
  o.supersamples = 1;
  o.width = o.height = 48;
  o.circle = {24, 24, 20};
  o.light = light;
  return SelectPixels(RenderObservation(truth, o), 0, {});
}

// A --reference capture's layout, 240 x 120 on black: the measured sphere
// (60.2, 60.4) r 48 on the left, lit from the side (0.35, 0.3, 1) so its
// terminator runs a few pixels inside its unlit rim, noise 0.002. The grey
// ball goes on the right at (180.3, 59.8) r 40 (kSideLitBallCircle).
inline RenderOptions SideLitPairScene() {
  RenderOptions o;
  o.width = 240;
  o.height = 120;
  o.light = {0.35, 0.3, 1.0};
  o.noise_sigma = 0.002;
  o.circle = {60.2, 60.4, 48.0};
  return o;
}
inline const Circle kSideLitBallCircle{180.3, 59.8, 40.0};

// Two renders of one size as one picture, the columns from `from_col` on
// taken from `right`: two spheres side by side on the same backdrop.
inline Image SideBySide(Image left, const Image& right, int from_col) {
  for (int row = 0; row < left.height; ++row)
    for (int col = from_col; col < left.width; ++col)
      for (int c = 0; c < 3; ++c) left.At(col, row)[c] = right.At(col, row)[c];
  return left;
}

// The material as a picture under a light of RGB intensity `light` shows it:
// every weight times the light's channel (a scalar ks becomes a coloured
// one), so that fitting it back needs that light divided out.
inline Material UnderLight(const Material& m, const Eigen::Vector3d& light) {
  Material seen = m;
  seen.colored_specular = true;
  seen.ks = m.ks.cwiseProduct(light);
  seen.kd = m.kd.cwiseProduct(light);
  seen.ambient = m.ambient.cwiseProduct(light);
  return seen;
}

// Renders, writes through `path` (so the file format is part of the trip),
// reads back, and wraps the result as an observation.
inline Observation RenderThroughFile(const Material& material,
                                     const RenderOptions& options,
                                     const std::string& path,
                                     const WriteOptions& write = {}) {
  WriteImage(path, RenderSphere(material, options), write);
  Observation o;
  o.image = std::make_shared<Image>(ReadImage(path));
  o.sphere = options.circle;
  o.light = options.light;
  o.label = path;
  return o;
}

}  // namespace ctfit::testing
