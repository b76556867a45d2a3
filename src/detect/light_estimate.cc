#include "ctfit/detect/light_estimate.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <vector>

#include "ctfit/detect/highlight.h"
#include "ctfit/image/color.h"

namespace ctfit {
namespace {

struct ShadedPixel {
  Eigen::Vector3d n;
  double y;
};

// Least squares y ~ a + b.n over `pixels` where `use`; false if degenerate.
bool FitLambert(const std::vector<ShadedPixel>& pixels,
                const std::vector<uint8_t>& use,
                double* a,
                Eigen::Vector3d* b) {
  Eigen::Matrix4d ata = Eigen::Matrix4d::Zero();
  Eigen::Vector4d aty = Eigen::Vector4d::Zero();
  int count = 0;
  for (size_t i = 0; i < pixels.size(); ++i) {
    if (!use[i]) continue;
    const Eigen::Vector4d row(1.0, pixels[i].n.x(), pixels[i].n.y(), pixels[i].n.z());
    ata.noalias() += row * row.transpose();
    aty += row * pixels[i].y;
    ++count;
  }
  if (count < 16) return false;
  const Eigen::LDLT<Eigen::Matrix4d> ldlt(ata);
  if (ldlt.info() != Eigen::Success) return false;
  const Eigen::Vector4d x = ldlt.solve(aty);
  if (!x.allFinite()) return false;
  *a = x(0);
  *b = x.tail<3>();
  return true;
}

}  // namespace

LightEstimate EstimateLightDirection(const Image& image, const Circle& circle) {
  LightEstimate out;
  out.source = "none";
  std::vector<ShadedPixel> pixels;
  const double reach = 0.95 * circle.radius_px;
  const int x0 = std::max(0, int(std::floor(circle.cx_px - reach)));
  const int x1 = std::min(image.width - 1, int(std::ceil(circle.cx_px + reach)));
  const int y0 = std::max(0, int(std::floor(circle.cy_px - reach)));
  const int y1 = std::min(image.height - 1, int(std::ceil(circle.cy_px + reach)));
  // Large spheres: every k-th pixel is plenty for four unknowns.
  const int step = std::max(1, int(circle.radius_px / 150.0));
  for (int row = y0; row <= y1; row += step) {
    for (int col = x0; col <= x1; col += step) {
      const auto n = SphereNormalAt(circle, col + 0.5, row + 0.5);
      if (!n || NormalizedRadius(circle, col + 0.5, row + 0.5) > 0.95 ||
          image.IsSaturated(col, row))
        continue;
      const double y = Rec709Luminance(image.At(col, row));
      if (std::isfinite(y)) pixels.push_back({*n, y});
    }
  }
  if (pixels.size() < 16) return out;

  std::vector<double> sorted(pixels.size());
  for (size_t i = 0; i < pixels.size(); ++i) sorted[i] = pixels[i].y;
  const size_t q99 = size_t(0.99 * double(sorted.size() - 1));
  std::nth_element(sorted.begin(), sorted.begin() + q99, sorted.end());
  const double bright = sorted[q99];
  double y_min = sorted.front();
  for (double v : sorted) y_min = std::min(y_min, v);

  // First guess: the luminance-weighted mean normal.
  Eigen::Vector3d l = Eigen::Vector3d::Zero();
  for (const ShadedPixel& p : pixels) l += (p.y - y_min) * p.n;
  l = l.norm() > 0 ? l.normalized() : Eigen::Vector3d(0, 0, 1);
  double a = 0.0;
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  bool have_fit = false;
  std::vector<uint8_t> use(pixels.size());
  std::vector<uint8_t> outlier(pixels.size(), 0);  // brighter than Lambert: the highlight
  for (size_t i = 0; i < pixels.size(); ++i) outlier[i] = pixels[i].y >= bright;
  double spread = 0.0;  // robust sigma of the Lambert residuals
  for (int round = 0; round < 8; ++round) {
    for (size_t i = 0; i < pixels.size(); ++i) use[i] = pixels[i].n.dot(l) > 0.15 && !outlier[i];
    if (!FitLambert(pixels, use, &a, &b) || !(b.norm() > 0)) break;
    have_fit = true;
    const Eigen::Vector3d next = b.normalized();
    // A specular lobe sits above the Lambert fit: drop pixels whose excess
    // is far outside the residuals' spread (MAD) and fit again.
    std::vector<double> residuals;
    for (size_t i = 0; i < pixels.size(); ++i) {
      if (pixels[i].n.dot(next) > 0.15)
        residuals.push_back(std::abs(pixels[i].y - a - b.dot(pixels[i].n)));
    }
    if (residuals.empty()) break;
    std::nth_element(residuals.begin(), residuals.begin() + residuals.size() / 2, residuals.end());
    spread = 1.4826 * residuals[residuals.size() / 2];
    size_t changed = 0;
    for (size_t i = 0; i < pixels.size(); ++i) {
      const bool is_outlier =
          pixels[i].y - a - b.dot(pixels[i].n) > 4.0 * spread + 1e-6 || pixels[i].y >= bright;
      changed += is_outlier != bool(outlier[i]);
      outlier[i] = is_outlier;
    }
    const bool settled = next.dot(l) > std::cos(0.01 * M_PI / 180.0) && changed == 0;
    l = next;
    if (settled) break;
  }
  out.from_shading = l;
  out.direction = l;
  out.source = "shading";
  if (!have_fit) return out;

  // The highlight: the excess over Lambert, weighted, gives the normal where
  // the specular peaks, n = h. Trusted when it stands out of the noise and
  // the diffuse shading both.
  double peak_excess = 0.0, weight = 0.0;
  Eigen::Vector3d h = Eigen::Vector3d::Zero();
  // Only where Lambert holds: below n.l = 0.15 the clamp makes the linear
  // prediction too dark, which would look like excess.
  auto lambert_holds = [&](size_t i) { return pixels[i].n.dot(l) > 0.15; };
  for (size_t i = 0; i < pixels.size(); ++i) {
    if (lambert_holds(i)) peak_excess = std::max(peak_excess, pixels[i].y - a - b.dot(pixels[i].n));
  }
  for (size_t i = 0; i < pixels.size(); ++i) {
    if (!lambert_holds(i)) continue;
    const double excess = pixels[i].y - a - b.dot(pixels[i].n);
    if (excess > 0.5 * peak_excess) {
      // Weight by the excess above the half-peak level, so the lobe's core
      // decides and its skirt does not.
      h += (excess - 0.5 * peak_excess) * pixels[i].n;
      weight += excess - 0.5 * peak_excess;
    }
  }
  const double diffuse_peak = std::max(a + b.norm(), 1e-6);
  const bool stands_out =
      weight > 0 && peak_excess > 0.05 * diffuse_peak && peak_excess > 8.0 * spread;
  if (stands_out && h.norm() > 0) {
    const Eigen::Vector3d n = h.normalized();
    out.direction = (2.0 * n.dot(kViewDirection) * n - kViewDirection).normalized();
    out.source = "highlight";
    return out;
  }
  // A clipped highlight is not in `pixels`: its centroid.
  const std::optional<Highlight> clipped = FindHighlight(image, circle);
  if (clipped && clipped->pixels < 0.1 * M_PI * circle.radius_px * circle.radius_px) {
    const auto n = SphereNormalAt(circle, clipped->centroid_px.x(), clipped->centroid_px.y());
    if (n && clipped->peak > 1.25 * std::max(a + b.dot(*n), 1e-6)) {
      out.direction = MirrorLightDirection(circle, clipped->centroid_px);
      out.source = "highlight";
    }
  }
  return out;
}

}  // namespace ctfit
