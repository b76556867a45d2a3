// Rendering a sphere of a material under one light with the model's own
// templates, supersampled per pixel (render_sphere.h).
#include "ctfit/render/render_sphere.h"

#include <cmath>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>

#include "ctfit/util/enum_names.h"

namespace ctfit {

namespace {
constexpr EnumName<Backdrop> kBackdrops[] = {{Backdrop::kFlat, "flat"},
                                             {Backdrop::kGradient, "gradient"},
                                             {Backdrop::kNoise, "noise"},
                                             {Backdrop::kBright, "bright"},
                                             {Backdrop::kFloor, "floor"}};
}  // namespace

const char* BackdropName(Backdrop b) { return NameOf(b, kBackdrops); }

Backdrop ParseBackdrop(const std::string& name) {
  if (const std::optional<Backdrop> b = ValueOf(name, kBackdrops)) return *b;
  throw std::invalid_argument("backdrop '" + name +
                              "' is not flat, gradient, noise, bright or floor");
}

namespace {

// The backdrop's linear value at image point (x, y).
class BackdropSampler {
 public:
  explicit BackdropSampler(const RenderOptions& o) : o_(o) {
    if (o.backdrop == Backdrop::kNoise) {
      cells_x_ = o.width / kCell + 3;
      cells_y_ = o.height / kCell + 3;
      std::mt19937_64 rng(o.seed + 1000);
      std::uniform_real_distribution<double> u(0.05, 0.5);
      grid_.resize(size_t(cells_x_) * cells_y_);
      for (double& g : grid_) g = u(rng);
    }
  }

  Eigen::Vector3d operator()(double x, double y) const {
    switch (o_.backdrop) {
      case Backdrop::kFlat:
        return o_.background;
      case Backdrop::kGradient:
        return Eigen::Vector3d::Constant(0.05 + 0.55 * x / o_.width);
      case Backdrop::kBright:
        return Eigen::Vector3d::Constant(0.95);
      case Backdrop::kFloor: {
        const double horizon = o_.circle.cy_px + 0.5 * o_.circle.radius_px;
        if (y < horizon) return o_.background;
        return Eigen::Vector3d::Constant(
            0.25 + 0.2 * std::min(1.0, (y - horizon) / (o_.height - horizon + 1)));
      }
      case Backdrop::kNoise: {
        // Bilinear value noise on a coarse random grid: smooth at the scale
        // of a few pixels, like out-of-focus texture.
        const double gx = x / kCell, gy = y / kCell;
        const int ix = int(gx), iy = int(gy);
        const double fx = gx - ix, fy = gy - iy;
        auto at = [&](int cx, int cy) { return grid_[size_t(cy) * cells_x_ + cx]; };
        const double v = (1 - fy) * ((1 - fx) * at(ix, iy) + fx * at(ix + 1, iy)) +
                         fy * ((1 - fx) * at(ix, iy + 1) + fx * at(ix + 1, iy + 1));
        return Eigen::Vector3d::Constant(v);
      }
    }
    return o_.background;
  }

 private:
  static constexpr int kCell = 16;
  const RenderOptions& o_;
  int cells_x_ = 0, cells_y_ = 0;
  std::vector<double> grid_;
};

}  // namespace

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
  const BackdropSampler backdrop(options);

  // Average of the shading (sphere) or background at k x k sub-pixel points.
  auto sample_pixel = [&](int col, int row, int k) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (int sy = 0; sy < k; ++sy) {
      for (int sx = 0; sx < k; ++sx) {
        const double x = col + (sx + 0.5) / k;
        const double y = row + (sy + 0.5) / k;
        const auto n = SphereNormalAt(circle, x, y);
        sum += n ? ShadeMaterial(material, *n, l, options.light_intensity) : backdrop(x, y);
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
        value =
            options.backdrop == Backdrop::kFlat ? options.background : sample_pixel(col, row, 2);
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
