#include "ctfit/render/render_sphere.h"

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

namespace ctfit {

void RenderOptions::Check() const {
  if (width < 1 || height < 1 || int64_t(width) * height > 400'000'000) {
    throw std::invalid_argument("size " + std::to_string(width) + "x" + std::to_string(height) +
                                " is not between 1x1 and 400 megapixels");
  }
  circle.Check();
  NormalizedDirection(light, "light");
  if (!light_intensity.allFinite() || (light_intensity.array() < 0).any()) {
    throw std::invalid_argument("light intensity must be finite and >= 0");
  }
  if (!background.allFinite()) throw std::invalid_argument("background must be finite");
  if (supersamples < 1 || supersamples > 64 || edge_supersamples < 1 || edge_supersamples > 64) {
    throw std::invalid_argument("supersamples must be between 1 and 64");
  }
  if (!std::isfinite(noise_sigma) || noise_sigma < 0) {
    throw std::invalid_argument("noise sigma must be finite and >= 0");
  }
}

Image RenderSphere(const Material& material, const RenderOptions& options) {
  options.Check();
  material.Check();
  const Eigen::Vector3d l = NormalizedDirection(options.light, "light");
  const Circle& circle = options.circle;
  Image image(options.width, options.height);

  // Average of the shading (sphere) or background at k x k sub-pixel points.
  auto sample_pixel = [&](int col, int row, int k) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (int sy = 0; sy < k; ++sy) {
      for (int sx = 0; sx < k; ++sx) {
        const double x = col + (sx + 0.5) / k;
        const double y = row + (sy + 0.5) / k;
        const auto n = SphereNormalAt(circle, x, y);
        sum += n ? ShadeMaterial(material, *n, l, options.light_intensity) : options.background;
      }
    }
    return Eigen::Vector3d(sum / double(k * k));
  };

  for (int row = 0; row < options.height; ++row) {
    for (int col = 0; col < options.width; ++col) {
      const Eigen::Vector2d p = PixelCenter(col, row);
      const double dist = NormalizedRadius(circle, p.x(), p.y()) * circle.radius_px;
      Eigen::Vector3d value;
      if (dist > circle.radius_px + kHalfPixelDiagonal) {
        value = options.background;
      } else if (dist < circle.radius_px - kHalfPixelDiagonal) {
        value = sample_pixel(col, row, options.supersamples);
      } else {
        value = sample_pixel(col, row, options.edge_supersamples);
      }
      float* px = image.At(col, row);
      for (int c = 0; c < 3; ++c) px[c] = float(value[c]);
    }
  }

  if (options.noise_sigma > 0) {
    std::mt19937_64 rng(options.seed);
    std::normal_distribution<double> noise(0.0, options.noise_sigma);
    for (float& v : image.rgb) v = float(v + noise(rng));
  }
  return image;
}

}  // namespace ctfit
