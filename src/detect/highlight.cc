// A mirror sphere's highlight and the light direction it gives (highlight.h).
#include "ctfit/detect/highlight.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "ctfit/image/color.h"

namespace ctfit {

namespace {

// Discs larger than this many pixels sample every k-th pixel for the 99th
// percentile (a 24 MP photograph's sphere holds millions; the percentile
// of a quarter million is the same to well under a percent).
constexpr size_t kExactPercentilePixels = size_t(1) << 18;

}  // namespace

std::optional<Highlight> FindHighlight(const Image& image, const Circle& circle) {
  const double reach = 0.98 * circle.radius_px;
  const int x0 = std::max(0, int(std::floor(circle.cx_px - reach)));
  const int x1 = std::min(image.width - 1, int(std::ceil(circle.cx_px + reach)));
  const int y0 = std::max(0, int(std::floor(circle.cy_px - reach)));
  const int y1 = std::min(image.height - 1, int(std::ceil(circle.cy_px + reach)));
  if (x1 < x0 || y1 < y0) return std::nullopt;
  const int w = x1 - x0 + 1, h = y1 - y0 + 1;
  // The disc's luminance, NaN outside it (or where not finite), computed
  // when asked: no copy of a large disc is kept.
  // Squared distances: a square root per pixel of a large disc costs more
  // than the rest of the search.
  const double inside_r2 = reach * reach;
  auto lum_at = [&](int col, int row) -> float {
    const double dx = col + 0.5 - circle.cx_px, dy = row + 0.5 - circle.cy_px;
    if (!(dx * dx + dy * dy < inside_r2)) return NAN;
    const float y = Rec709Luminance(image.At(col, row));
    return std::isfinite(y) ? y : NAN;
  };
  const double disc_px = M_PI * reach * reach;
  const size_t stride =
      std::max<size_t>(1, size_t(std::ceil(disc_px / double(kExactPercentilePixels))));
  std::vector<float> inside;
  inside.reserve(size_t(disc_px / double(stride)) + 16);
  int peak_col = -1, peak_row = -1;
  float peak = 0.0f;
  size_t seen_inside = 0;
  for (int row = y0; row <= y1; ++row) {
    for (int col = x0; col <= x1; ++col) {
      const float y = lum_at(col, row);
      if (std::isnan(y)) continue;
      if (seen_inside++ % stride == 0) inside.push_back(y);
      if (peak_col < 0 || y > peak) {
        peak = y;
        peak_col = col;
        peak_row = row;
      }
    }
  }
  if (peak_col < 0 || peak <= 0) return std::nullopt;
  const size_t q = size_t(0.99 * double(inside.size() - 1));
  std::nth_element(inside.begin(), inside.begin() + q, inside.end());
  const float level = 0.5f * (inside[q] + peak);
  if (!(peak > 1.5f * inside[q])) return std::nullopt;  // no highlight stands out
  // Flood fill from the peak over pixels above the level.
  std::vector<bool> seen(size_t(w) * h, false);
  std::vector<std::pair<int, int>> stack = {{peak_col, peak_row}};
  seen[size_t(peak_row - y0) * w + (peak_col - x0)] = true;
  double sx = 0, sy = 0, sw = 0;
  int count = 0;
  while (!stack.empty()) {
    const auto [col, row] = stack.back();
    stack.pop_back();
    const double weight = lum_at(col, row) - level;
    sx += weight * (col + 0.5);
    sy += weight * (row + 0.5);
    sw += weight;
    ++count;
    for (const auto& [dx, dy] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
      const int nx = col + dx, ny = row + dy;
      if (nx < x0 || ny < y0 || nx > x1 || ny > y1) continue;
      const size_t n = size_t(ny - y0) * w + (nx - x0);
      if (seen[n]) continue;
      // NaN (outside the disc) compares false.
      if (lum_at(nx, ny) > level) {
        seen[n] = true;
        stack.push_back({nx, ny});
      }
    }
  }
  if (!(sw > 0)) return std::nullopt;
  return Highlight{{sx / sw, sy / sw}, count, peak};
}

Eigen::Vector3d MirrorLightDirection(const Circle& circle, const Eigen::Vector2d& highlight_px) {
  const auto n = SphereNormalAt(circle, highlight_px.x(), highlight_px.y());
  const Eigen::Vector3d normal = n ? *n : Eigen::Vector3d(0, 0, 1);
  return (2.0 * normal.dot(kViewDirection) * normal - kViewDirection).normalized();
}

}  // namespace ctfit
