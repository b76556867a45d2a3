// The shading test of a circle (sphere_evidence.h): a robust fit of the
// disc's luminance by shading on the implied normals against a flat disc.
#include "ctfit/detect/sphere_evidence.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <vector>

#include "ctfit/detect/highlight.h"
#include "ctfit/image/color.h"

namespace ctfit {
namespace {

// The features' order: planar terms, then the quadratic ones, then n_z's.
constexpr int kPlanarTerms = 3;
constexpr int kQuadraticTerms = 6;
constexpr int kSphereTerms = 9;

struct Samples {
  std::vector<Eigen::Matrix<double, kSphereTerms, 1>> features;
  std::vector<double> lum;
  std::vector<double> noise_response;  // |Immerkaer mask response| per sample
};

// The Immerkaer noise mask (luminance_maps.cc's NoiseSigma) at one pixel, or
// a negative value where it does not fit in the image.
double NoiseResponse(const Image& image, int col, int row) {
  if (col < 1 || row < 1 || col + 1 >= image.width || row + 1 >= image.height) return -1;
  constexpr double kMask[3][3] = {{1, -2, 1}, {-2, 4, -2}, {1, -2, 1}};
  double sum = 0;
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx)
      sum += kMask[dy + 1][dx + 1] * Rec709Luminance(image.At(col + dx, row + dy));
  return std::isfinite(sum) ? std::abs(sum) : -1;
}

// Rim pixels mix sphere and background, and a circle is known to a pixel or
// so: the sample stays kEvidenceRimMarginPx inside it. Within that, as far
// out as kEvidenceMaxRho, since n_z differs most from a smooth function of
// position near the rim.
double MaxRho(double radius_px) {
  return std::min(kEvidenceMaxRho, 1.0 - kEvidenceRimMarginPx / radius_px);
}

Samples SampleDisc(const Image& image, const Circle& c) {
  Samples s;
  // About 5000 samples at most: pi (0.97 r / stride)^2 <= 5000.
  const int stride = std::max(1, int(std::ceil(c.radius_px / 43)));
  const double max_rho = MaxRho(c.radius_px);
  const int x0 = std::max(0, int(std::floor(c.cx_px - c.radius_px)));
  const int x1 = std::min(image.width - 1, int(std::ceil(c.cx_px + c.radius_px)));
  const int y0 = std::max(0, int(std::floor(c.cy_px - c.radius_px)));
  const int y1 = std::min(image.height - 1, int(std::ceil(c.cy_px + c.radius_px)));
  for (int row = y0; row <= y1; row += stride) {
    for (int col = x0; col <= x1; col += stride) {
      const auto n = SphereNormalAt(c, col + 0.5, row + 0.5);
      if (!n || n->head<2>().norm() > max_rho) continue;
      const double y = Rec709Luminance(image.At(col, row));
      if (!std::isfinite(y)) continue;
      const double nx = n->x(), ny = n->y(), nz = n->z();
      Eigen::Matrix<double, kSphereTerms, 1> f;
      f << 1, nx, ny, nx * nx, nx * ny, ny * ny, nz, nz * nx, nz * ny;
      s.features.push_back(f);
      s.lum.push_back(y);
      const double r = NoiseResponse(image, col, row);
      if (r >= 0) s.noise_response.push_back(r);
    }
  }
  return s;
}

// The weighted normal equations of all kSphereTerms features. The features
// are ordered planar, quadratic, sphere, so a model of the first `terms`
// features has its equations in the top-left corner: one pass over the
// samples serves all three fits.
struct NormalEquations {
  Eigen::Matrix<double, kSphereTerms, kSphereTerms> ata;
  Eigen::Matrix<double, kSphereTerms, 1> atb;
};

NormalEquations Accumulate(const Samples& s, const std::vector<double>& w) {
  NormalEquations eq;
  eq.ata.setZero();
  eq.atb.setZero();
  for (size_t i = 0; i < s.lum.size(); ++i) {
    const Eigen::Matrix<double, kSphereTerms, 1>& f = s.features[i];
    // The lower triangle only; the matrix is symmetric.
    for (int col = 0; col < kSphereTerms; ++col) {
      const double wf = w[i] * f[col];
      for (int row = col; row < kSphereTerms; ++row) eq.ata(row, col) += wf * f[row];
    }
    eq.atb += w[i] * s.lum[i] * f;
  }
  eq.ata.triangularView<Eigen::StrictlyUpper>() = eq.ata.transpose();
  return eq;
}

// The residuals of the least-squares fit of the first `terms` features.
std::vector<double> Residuals(const Samples& s, const NormalEquations& eq, int terms) {
  Eigen::MatrixXd ata = eq.ata.topLeftCorner(terms, terms);
  const Eigen::VectorXd atb = eq.atb.head(terms);
  // A tiny ridge: a disc cut by the image border can make terms collinear.
  ata.diagonal().array() += 1e-9 * (ata.trace() / terms + 1e-30);
  const Eigen::VectorXd a = ata.ldlt().solve(atb);
  std::vector<double> r(s.lum.size());
  for (size_t i = 0; i < s.lum.size(); ++i) r[i] = s.lum[i] - s.features[i].head(terms).dot(a);
  return r;
}

double Median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

double WeightedMeanSquare(const std::vector<double>& r, const std::vector<double>& w) {
  double sum = 0, weight = 0;
  for (size_t i = 0; i < r.size(); ++i) {
    sum += w[i] * r[i] * r[i];
    weight += w[i];
  }
  return weight > 0 ? sum / weight : 0.0;
}

// Pixel noise: the Immerkaer estimate over the sampled pixels, floored at
// 1% of the disc's bright level: order-2 harmonics miss about 1% of a
// Lambertian shading, so a residual that small is the model's own, and a
// noise-free render or a dark uniform disc (measured noise 0) is judged
// against that.
double DiscNoise(const Samples& s) {
  double noise = 0;
  if (!s.noise_response.empty()) {
    double sum = 0;
    for (double r : s.noise_response) sum += r;
    noise = std::sqrt(M_PI / 2) / 6.0 * sum / double(s.noise_response.size());
  }
  std::vector<double> lum = s.lum;
  const size_t k = size_t(0.95 * double(lum.size() - 1));
  std::nth_element(lum.begin(), lum.begin() + k, lum.end());
  return std::max({noise, 0.01 * std::abs(lum[k]), 1e-6});
}

// A mirror ball has no shading to explain: it is the dark reflection of its
// surroundings but for one compact highlight (highlight.h). The evidence is
// 1 - 10 p95 / peak (how far the highlight outshines the rest of the disc) where
// the highlight is at least kMirrorMinPixels and at most kMirrorMaxShare of
// the disc, 0 otherwise.
constexpr double kMirrorDarkRatio = 10.0;

double MirrorEvidence(const Image& image, const Circle& circle, const Samples& s) {
  const auto highlight = FindHighlight(image, circle);
  const double disc_px = M_PI * circle.radius_px * circle.radius_px;
  if (!highlight || highlight->pixels < kMirrorMinPixels ||
      highlight->pixels > kMirrorMaxShare * disc_px || !(highlight->peak > 0)) {
    return 0.0;
  }
  std::vector<double> lum = s.lum;
  const size_t k = size_t(0.95 * double(lum.size() - 1));
  std::nth_element(lum.begin(), lum.begin() + k, lum.end());
  return std::clamp(1.0 - kMirrorDarkRatio * std::max(0.0, lum[k]) / highlight->peak, 0.0, 1.0);
}

}  // namespace

ShadingEvidence SphereShadingEvidence(const Image& image, const Circle& circle) {
  circle.Check();
  ShadingEvidence e;
  const Samples s = SampleDisc(image, circle);
  e.samples = int(s.lum.size());
  if (e.samples < 30) return e;
  e.noise = DiscNoise(s);
  // Huber IRLS on the sphere model; k = 1.345 scale gives 95% efficiency
  // on Gaussian noise.
  std::vector<double> w(s.lum.size(), 1.0), r;
  for (int iteration = 0; iteration < 5; ++iteration) {
    r = Residuals(s, Accumulate(s, w), kSphereTerms);
    std::vector<double> abs_r(r.size());
    for (size_t i = 0; i < r.size(); ++i) abs_r[i] = std::abs(r[i]);
    const double scale = std::max(1.4826 * Median(abs_r), e.noise);
    for (size_t i = 0; i < r.size(); ++i)
      w[i] = abs_r[i] <= 1.345 * scale ? 1.0 : 1.345 * scale / abs_r[i];
  }
  const NormalEquations eq = Accumulate(s, w);
  const double v_sphere = WeightedMeanSquare(Residuals(s, eq, kSphereTerms), w);
  const double v_planar = WeightedMeanSquare(Residuals(s, eq, kPlanarTerms), w);
  const double v_quadratic = WeightedMeanSquare(Residuals(s, eq, kQuadraticTerms), w);
  if (!(v_planar > 0)) return e;
  e.explained = std::clamp(1.0 - v_sphere / v_planar, 0.0, 1.0);
  e.beyond_quadratic = v_quadratic > 0 ? std::clamp(1.0 - v_sphere / v_quadratic, 0.0, 1.0) : 0.0;
  e.within_noise = 1.0 / (1.0 + v_sphere / (kEvidenceNoiseFactor * e.noise * e.noise));
  e.snr = std::sqrt(std::max(0.0, v_planar - v_sphere)) / e.noise;
  const double snr2 = e.snr * e.snr, half2 = kEvidenceSnrHalf * kEvidenceSnrHalf;
  e.confidence = e.explained * std::max(e.beyond_quadratic, e.within_noise) * snr2 / (snr2 + half2);
  e.mirror = MirrorEvidence(image, circle, s);
  e.confidence = std::max(e.confidence, e.mirror);
  return e;
}

}  // namespace ctfit
