// A mirror sphere's highlight and the light direction it gives (highlight.h).
#include "ctfit/detect/highlight.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "ctfit/image/color.h"

namespace ctfit {

std::optional<Highlight> FindHighlight(const Image& image, const Circle& circle) {
  const double reach = 0.98 * circle.radius_px;
  const int x0 = std::max(0, int(std::floor(circle.cx_px - reach)));
  const int x1 = std::min(image.width - 1, int(std::ceil(circle.cx_px + reach)));
  const int y0 = std::max(0, int(std::floor(circle.cy_px - reach)));
  const int y1 = std::min(image.height - 1, int(std::ceil(circle.cy_px + reach)));
  if (x1 < x0 || y1 < y0) return std::nullopt;
  const int w = x1 - x0 + 1, h = y1 - y0 + 1;
  std::vector<float> lum(size_t(w) * h, -1.0f);  // -1: outside the disc
  std::vector<float> inside;
  int peak_index = -1;
  for (int row = y0; row <= y1; ++row) {
    for (int col = x0; col <= x1; ++col) {
      if (!(NormalizedRadius(circle, col + 0.5, row + 0.5) < 0.98)) continue;
      const float* p = image.At(col, row);
      const float y = Rec709Luminance(p);
      if (!std::isfinite(y)) continue;
      const size_t k = size_t(row - y0) * w + (col - x0);
      lum[k] = y;
      inside.push_back(y);
      if (peak_index < 0 || y > lum[peak_index]) peak_index = int(k);
    }
  }
  if (peak_index < 0 || lum[peak_index] <= 0) return std::nullopt;
  const float peak = lum[peak_index];
  const size_t q = size_t(0.99 * double(inside.size() - 1));
  std::nth_element(inside.begin(), inside.begin() + q, inside.end());
  const float level = 0.5f * (inside[q] + peak);
  if (!(peak > 1.5f * inside[q])) return std::nullopt;  // no highlight stands out
  // Flood fill from the peak over pixels above the level.
  std::vector<uint8_t> seen(lum.size(), 0);
  std::vector<int> stack = {peak_index};
  seen[peak_index] = 1;
  double sx = 0, sy = 0, sw = 0;
  int count = 0;
  while (!stack.empty()) {
    const int k = stack.back();
    stack.pop_back();
    const int cx = k % w, cy = k / w;
    const double weight = lum[k] - level;
    sx += weight * (x0 + cx + 0.5);
    sy += weight * (y0 + cy + 0.5);
    sw += weight;
    ++count;
    for (const auto& [dx, dy] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
      const int nx = cx + dx, ny = cy + dy;
      if (nx < 0 || ny < 0 || nx >= w || ny >= h) continue;
      const int n = ny * w + nx;
      if (!seen[n] && lum[n] > level) {
        seen[n] = 1;
        stack.push_back(n);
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
