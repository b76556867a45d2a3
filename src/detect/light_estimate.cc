// The light direction from the diffuse shading and the highlight of a sphere
// (light_estimate.h says how the two cues combine).
#include "ctfit/detect/light_estimate.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <optional>
#include <utility>
#include <vector>

#include "ctfit/detect/highlight.h"
#include "ctfit/image/color.h"
#include "ctfit/util/median.h"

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

// The spacing, px, of a square grid that puts about kShadingLightPixels on
// the disc of radius 0.95 r.
int ShadingGridStep(double radius_px) {
  return std::max(1, int(std::lround(0.95 * radius_px * std::sqrt(M_PI / kShadingLightPixels))));
}

// The disc's pixels within 0.95 of the radius (where the normals are
// trusted), unsaturated and finite, every step-th pixel in each direction.
std::vector<ShadedPixel> ShadedPixels(const Image& image, const Circle& circle, int step) {
  std::vector<ShadedPixel> pixels;
  const double reach = 0.95 * circle.radius_px;
  const int x0 = std::max(0, int(std::floor(circle.cx_px - reach)));
  const int x1 = std::min(image.width - 1, int(std::ceil(circle.cx_px + reach)));
  const int y0 = std::max(0, int(std::floor(circle.cy_px - reach)));
  const int y1 = std::min(image.height - 1, int(std::ceil(circle.cy_px + reach)));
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
  return pixels;
}

// The diffuse shading y ~ a + b.n and the light l = b / |b| it gives.
struct ShadingFit {
  Eigen::Vector3d l = Eigen::Vector3d(0, 0, 1);
  double a = 0.0;
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  double spread = 0.0;  // robust sigma of the Lambert residuals
  bool have_fit = false;

  // How far a pixel lies above the Lambert prediction.
  double Excess(const ShadedPixel& p) const { return p.y - a - b.dot(p.n); }
  // Far above it, by more than 4 of the residuals' spreads: the highlight's.
  bool FarAbove(const ShadedPixel& p) const { return Excess(p) > 4.0 * spread + 1e-6; }
};

// The 99th percentile of the luminance: at and above it a pixel is taken for
// the highlight (not Lambert) from the start.
double BrightLevel(const std::vector<ShadedPixel>& pixels) {
  std::vector<double> sorted(pixels.size());
  for (size_t i = 0; i < pixels.size(); ++i) sorted[i] = pixels[i].y;
  const size_t q99 = size_t(0.99 * double(sorted.size() - 1));
  std::nth_element(sorted.begin(), sorted.begin() + q99, sorted.end());
  return sorted[q99];
}

// First guess: the mean normal weighted by luminance above the darkest pixel.
Eigen::Vector3d LuminanceWeightedNormal(const std::vector<ShadedPixel>& pixels) {
  double y_min = pixels.front().y;
  for (const ShadedPixel& p : pixels) y_min = std::min(y_min, p.y);
  Eigen::Vector3d l = Eigen::Vector3d::Zero();
  for (const ShadedPixel& p : pixels) l += (p.y - y_min) * p.n;
  return l.norm() > 0 ? l.normalized() : Eigen::Vector3d(0, 0, 1);
}

// The median of absolute residuals as a Gaussian sigma (the MAD's 1.4826).
double RobustSigma(std::vector<double> absolute_residuals) {
  return 1.4826 * Median(std::move(absolute_residuals));
}

// The spread (MAD, as a Gaussian sigma) of the Lambert residuals where
// n.next > 0.15; nothing if no pixel is lit there.
std::optional<double> ResidualSpread(const std::vector<ShadedPixel>& pixels,
                                     const ShadingFit& fit,
                                     const Eigen::Vector3d& next) {
  std::vector<double> residuals;
  for (const ShadedPixel& p : pixels) {
    if (p.n.dot(next) > 0.15) residuals.push_back(std::abs(fit.Excess(p)));
  }
  if (residuals.empty()) return std::nullopt;
  return RobustSigma(std::move(residuals));
}

// A specular lobe sits above the Lambert fit: marks the pixels whose excess
// is far outside the residuals' spread, or that are among the brightest.
// Returns how many marks changed.
size_t MarkOutliers(const std::vector<ShadedPixel>& pixels,
                    const ShadingFit& fit,
                    double bright,
                    std::vector<uint8_t>* outlier) {
  size_t changed = 0;
  for (size_t i = 0; i < pixels.size(); ++i) {
    const bool is_outlier = fit.FarAbove(pixels[i]) || pixels[i].y >= bright;
    changed += is_outlier != bool((*outlier)[i]);
    (*outlier)[i] = is_outlier;
  }
  return changed;
}

// Lambert fits on the pixels with n.l > 0.15 under the current estimate
// (below it the clamp max(n.l, 0) flattens the shading), the highlight's
// pixels left out, repeated until l and the outliers settle.
ShadingFit FitShading(const std::vector<ShadedPixel>& pixels) {
  const double bright = BrightLevel(pixels);
  ShadingFit fit;
  fit.l = LuminanceWeightedNormal(pixels);
  std::vector<uint8_t> use(pixels.size());
  std::vector<uint8_t> outlier(pixels.size(), 0);  // brighter than Lambert: the highlight
  for (size_t i = 0; i < pixels.size(); ++i) outlier[i] = pixels[i].y >= bright;
  for (int round = 0; round < 8; ++round) {
    for (size_t i = 0; i < pixels.size(); ++i)
      use[i] = pixels[i].n.dot(fit.l) > 0.15 && !outlier[i];
    if (!FitLambert(pixels, use, &fit.a, &fit.b) || !(fit.b.norm() > 0)) break;
    fit.have_fit = true;
    const Eigen::Vector3d next = fit.b.normalized();
    const std::optional<double> spread = ResidualSpread(pixels, fit, next);
    if (!spread) break;
    fit.spread = *spread;
    const size_t changed = MarkOutliers(pixels, fit, bright, &outlier);
    const bool settled = next.dot(fit.l) > std::cos(0.01 * M_PI / 180.0) && changed == 0;
    fit.l = next;
    if (settled) break;
  }
  return fit;
}

// The highlight: the excess over Lambert, weighted, gives the normal where
// the specular peaks, n = h. Trusted when it stands out of the noise and
// the diffuse shading both; nothing otherwise.
std::optional<Eigen::Vector3d> HighlightNormal(const std::vector<ShadedPixel>& pixels,
                                               const ShadingFit& fit) {
  double peak_excess = 0.0, weight = 0.0;
  Eigen::Vector3d h = Eigen::Vector3d::Zero();
  // Only where Lambert holds: below n.l = 0.15 the clamp makes the linear
  // prediction too dark, which would look like excess.
  auto lambert_holds = [&](const ShadedPixel& p) { return p.n.dot(fit.l) > 0.15; };
  for (const ShadedPixel& p : pixels) {
    if (lambert_holds(p)) peak_excess = std::max(peak_excess, fit.Excess(p));
  }
  for (const ShadedPixel& p : pixels) {
    if (!lambert_holds(p)) continue;
    const double excess = fit.Excess(p);
    if (excess > 0.5 * peak_excess) {
      // Weight by the excess above the half-peak level, so the lobe's core
      // decides and its skirt does not.
      h += (excess - 0.5 * peak_excess) * p.n;
      weight += excess - 0.5 * peak_excess;
    }
  }
  const double diffuse_peak = std::max(fit.a + fit.b.norm(), 1e-6);
  const bool stands_out =
      weight > 0 && peak_excess > 0.05 * diffuse_peak && peak_excess > 8.0 * fit.spread;
  if (!stands_out || !(h.norm() > 0)) return std::nullopt;
  return h.normalized();
}

// A clipped highlight is not among the shaded pixels: the light from its
// centroid, if it is small and clearly brighter than the diffuse fit there.
std::optional<Eigen::Vector3d> ClippedHighlightLight(const Image& image,
                                                     const Circle& circle,
                                                     const ShadingFit& fit) {
  const std::optional<Highlight> clipped = FindHighlight(image, circle);
  if (!clipped || clipped->pixels >= 0.1 * M_PI * circle.radius_px * circle.radius_px)
    return std::nullopt;
  const auto n = SphereNormalAt(circle, clipped->centroid_px.x(), clipped->centroid_px.y());
  if (!n || !(clipped->peak > 1.25 * std::max(fit.a + fit.b.dot(*n), 1e-6))) return std::nullopt;
  return MirrorLightDirection(circle, clipped->centroid_px);
}

}  // namespace

LightEstimate EstimateLightDirection(const Image& image, const Circle& circle) {
  LightEstimate out;
  out.source = "none";
  // Large spheres: every k-th pixel is plenty for four unknowns.
  const std::vector<ShadedPixel> pixels =
      ShadedPixels(image, circle, std::max(1, int(circle.radius_px / 150.0)));
  if (pixels.size() < 16) return out;
  const ShadingFit fit = FitShading(pixels);
  out.from_shading = fit.l;
  out.direction = fit.l;
  out.source = "shading";
  if (!fit.have_fit) return out;
  if (const std::optional<Eigen::Vector3d> n = HighlightNormal(pixels, fit)) {
    out.direction = (2.0 * n->dot(kViewDirection) * *n - kViewDirection).normalized();
    out.source = "highlight";
    return out;
  }
  if (const std::optional<Eigen::Vector3d> l = ClippedHighlightLight(image, circle, fit)) {
    out.direction = *l;
    out.source = "highlight";
  }
  return out;
}

std::optional<LambertShading> ShadingLambert(const Image& image, const Circle& circle) {
  const std::vector<ShadedPixel> pixels =
      ShadedPixels(image, circle, ShadingGridStep(circle.radius_px));
  if (pixels.size() < 16) return std::nullopt;
  const ShadingFit fit = FitShading(pixels);
  if (!fit.have_fit || !(fit.spread <= kMaxShadingSpread * fit.b.norm())) return std::nullopt;
  // Shading at least kMinShadingShare of the disc's mean luminance: a black
  // disc's |b| is round-off, whatever its spread.
  double mean = 0.0;
  for (const ShadedPixel& p : pixels) mean += p.y;
  mean /= double(pixels.size());
  if (!(fit.b.norm() >= kMinShadingShare * std::abs(mean))) return std::nullopt;
  return LambertShading{fit.l, fit.a, fit.b.norm()};
}

namespace {

// The pixels CompareLambertFits uses, with each circle's normals.
struct SharedPixels {
  std::vector<ShadedPixel> on_first, on_second;
};

SharedPixels SharedLitPixels(const Image& image,
                             const Circle& first,
                             const Circle& second,
                             const Eigen::Vector3d& light) {
  const int step = ShadingGridStep(std::min(first.radius_px, second.radius_px));
  SharedPixels out;
  // Both circles' boxes intersected, the grid anchored to the image: the same
  // pixels whichever circle comes first.
  const auto first_at = [step](int from) { return (from + step - 1) / step * step; };
  int x0 = 0, x1 = image.width - 1, y0 = 0, y1 = image.height - 1;
  for (const Circle* c : {&first, &second}) {
    const double reach = 0.95 * c->radius_px;
    x0 = std::max(x0, int(std::floor(c->cx_px - reach)));
    x1 = std::min(x1, int(std::ceil(c->cx_px + reach)));
    y0 = std::max(y0, int(std::floor(c->cy_px - reach)));
    y1 = std::min(y1, int(std::ceil(c->cy_px + reach)));
  }
  x0 = first_at(x0);
  y0 = first_at(y0);
  for (int row = y0; row <= y1; row += step) {
    for (int col = x0; col <= x1; col += step) {
      const double x = col + 0.5, y = row + 0.5;
      if (NormalizedRadius(first, x, y) > 0.95 || NormalizedRadius(second, x, y) > 0.95 ||
          image.IsSaturated(col, row))
        continue;
      const auto n1 = SphereNormalAt(first, x, y), n2 = SphereNormalAt(second, x, y);
      const double lum = Rec709Luminance(image.At(col, row));
      // Lit on both circles' normals: below n.l = 0.15 the clamp bends the
      // shading away from a + b.n.
      if (!n1 || !n2 || !std::isfinite(lum) || n1->dot(light) <= 0.15 || n2->dot(light) <= 0.15)
        continue;
      out.on_first.push_back({*n1, lum});
      out.on_second.push_back({*n2, lum});
    }
  }
  return out;
}

// Lambert fits for both circles' normals on the pixels marked `use`, with
// their residuals' robust spreads; false where either is degenerate.
bool FitBoth(const std::vector<ShadedPixel>* const sets[2],
             const std::vector<uint8_t>& use,
             ShadingFit fits[2]) {
  for (int j = 0; j < 2; ++j) {
    if (!FitLambert(*sets[j], use, &fits[j].a, &fits[j].b)) return false;
    std::vector<double> residuals;
    for (size_t i = 0; i < use.size(); ++i)
      if (use[i]) residuals.push_back(std::abs(fits[j].Excess((*sets[j])[i])));
    fits[j].spread = RobustSigma(std::move(residuals));
  }
  return true;
}

}  // namespace

std::optional<LambertComparison> CompareLambertFits(const Image& image,
                                                    const Circle& first,
                                                    const Circle& second,
                                                    const Eigen::Vector3d& light) {
  const SharedPixels shared = SharedLitPixels(image, first, second, light);
  const std::vector<ShadedPixel>& on_first = shared.on_first;
  const std::vector<ShadedPixel>& on_second = shared.on_second;
  if (on_first.size() < 16) return std::nullopt;
  // The highlight left out of both fits alike: the brightest 1%, and the
  // pixels both fits put far above their Lambert predictions (as FitShading
  // marks them), until the marks settle. Both: a pixel only one fit misses
  // is evidence against that circle's normals, not highlight.
  const double bright = BrightLevel(on_first);
  std::vector<uint8_t> use(on_first.size());
  for (size_t i = 0; i < on_first.size(); ++i) use[i] = on_first[i].y < bright;
  const std::vector<ShadedPixel>* sets[2] = {&on_first, &on_second};
  ShadingFit fits[2];
  bool current = false;  // the fits are of the present marks
  for (int round = 0; round < 8 && !current; ++round) {
    if (!FitBoth(sets, use, fits)) return std::nullopt;
    current = true;
    for (size_t i = 0; i < use.size(); ++i) {
      const bool above_both = fits[0].FarAbove(on_first[i]) && fits[1].FarAbove(on_second[i]);
      const bool keep = on_first[i].y < bright && !above_both;
      current = current && keep == bool(use[i]);
      use[i] = keep;
    }
  }
  if (!current && !FitBoth(sets, use, fits)) return std::nullopt;
  // Per pixel d = r_first^2 - r_second^2: the paired difference of the two
  // fits' squared residuals, whose mean over its standard error is the z.
  double sums[2] = {0.0, 0.0}, sum_d = 0.0, sum_dd = 0.0;
  size_t n = 0;
  for (size_t i = 0; i < use.size(); ++i) {
    if (!use[i]) continue;
    const double r0 = fits[0].Excess(on_first[i]), r1 = fits[1].Excess(on_second[i]);
    const double d = r0 * r0 - r1 * r1;
    sums[0] += r0 * r0;
    sums[1] += r1 * r1;
    sum_d += d;
    sum_dd += d * d;
    ++n;
  }
  if (n < 16) return std::nullopt;
  LambertComparison out;
  out.first_rms = std::sqrt(sums[0] / double(n));
  out.second_rms = std::sqrt(sums[1] / double(n));
  const double mean = sum_d / double(n);
  const double squared_error =
      std::max(0.0, sum_dd / double(n) - mean * mean) / double(n - 1);  // of the mean
  out.z = squared_error > 0 ? mean / std::sqrt(squared_error) : 0.0;
  return out;
}

std::optional<Eigen::Vector3d> ShadingLightDirection(const Image& image, const Circle& circle) {
  const std::optional<LambertShading> shading = ShadingLambert(image, circle);
  if (!shading) return std::nullopt;
  return shading->direction;
}

}  // namespace ctfit
