// The edge model's blurred sqrt term against an independent integration.
#include "ctfit/detect/edge_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

namespace ctfit {
namespace {

// g(x) = int_0^inf sqrt(u) N(x + u; sigma) du, substituted u = s^2 (du =
// 2 s ds) so the integrand 2 s^2 N(x + s^2) is smooth, by Simpson's rule.
double BlurredSqrt(double x, double sigma) {
  const double s_max = std::sqrt(std::max(0.0, -x) + 10 * sigma);
  const int n = 20000;  // even
  const double h = s_max / n;
  auto f = [&](double s) {
    const double z = (x + s * s) / sigma;
    return 2 * s * s * std::exp(-0.5 * z * z) / (sigma * std::sqrt(2 * M_PI));
  };
  double sum = f(0) + f(s_max);
  for (int i = 1; i < n; ++i) sum += (i % 2 ? 4 : 2) * f(i * h);
  return sum * h / 3;
}

TEST(EdgeModel, BlurredSqrtTermMatchesAnIndependentIntegration) {
  const double sigma = std::sqrt(1.0 + 1.0 / 12 + 1.0 / 6);  // the detector's profile blur
  const EdgeModel model(sigma);
  for (double x : {-11.0, -6.5, -3.0, -1.2, -0.3, 0.0, 0.25, 0.9, 2.0, 4.0, 9.0}) {
    double basis[EdgeModel::kNumBasis];
    model.ExactBasis(x, basis);
    const double expected = BlurredSqrt(x, sigma);
    // The table's linear interpolation at 0.01 px and its midpoint rule.
    EXPECT_NEAR(basis[3], expected, 2e-5 * (1 + expected)) << "x = " << x;
    double interpolated[EdgeModel::kNumBasis];
    model.Basis(x + 0.003, interpolated);
    EXPECT_NEAR(interpolated[3], BlurredSqrt(x + 0.003, sigma), 5e-5 * (1 + expected))
        << "x = " << x + 0.003;
  }
}

// The profile along a ray across an unlit rim: a sphere of radius r with
// Lambert shading kd max(n.l, 0) over an ambient level, n.l = rho d +
// sqrt(1 - rho^2) l_z (d < 0: the rim unlit), on a backdrop of its own
// level, with Gaussian noise per 1 px cell (a pixel's), blurred by a
// Gaussian of `sigma` (numerically, 0.005 px steps) and sampled every
// 0.25 px from t0.
std::vector<double> UnlitRimProfile(double r,
                                    double d,
                                    double lz,
                                    double ambient,
                                    double backdrop,
                                    double sigma,
                                    double t0,
                                    int samples,
                                    double noise,
                                    uint32_t seed) {
  auto sharp = [&](double t) {
    if (t >= r) return backdrop;
    const double rho = t / r;
    return ambient + 0.5 * std::max(0.0, rho * d + std::sqrt(1 - rho * rho) * lz);
  };
  std::mt19937 rng(seed);
  std::normal_distribution<double> gauss(0.0, noise);
  const int first_cell = int(std::floor(t0 - 7 * sigma));
  std::vector<double> cells(size_t(0.25 * samples + 14 * sigma + 2));
  for (double& c : cells) c = noise > 0 ? gauss(rng) : 0.0;
  std::vector<double> out(samples);
  for (int i = 0; i < samples; ++i) {
    const double t = t0 + 0.25 * i;
    double sum = 0, weight = 0;
    for (double u = -6 * sigma; u <= 6 * sigma; u += 0.005) {
      const double w = std::exp(-0.5 * u * u / (sigma * sigma));
      sum += w * (sharp(t + u) + cells[size_t(std::floor(t + u) - first_cell)]);
      weight += w;
    }
    out[i] = sum / weight;
  }
  return out;
}

// An unlit rim on a dim backdrop (ambient 0, backdrop 0.03) and on a grey
// one (ambient 0.01, backdrop 0.3), the terminator 0.5-3 px inside: the edge
// with the flat band, its width fitted from a guess 30% off, is the rim's,
// where on the dim backdrop the lit model (no band) is pulled off it by up
// to 0.4 px. The band's own width is loosely determined (it trades with the
// shading's terms); only the edge is asked for.
TEST(EdgeModel, AnUnlitRimIsPlacedWithItsFlatBand) {
  const double sigma = std::sqrt(1.0 + 1.0 / 12 + 1.0 / 6);
  const EdgeModel model(sigma);
  const double r = 100, lz = 0.97;
  double worst_lit_on_dim = 0.0;
  for (const double gap : {0.5, 1.0, 2.0, 3.0}) {
    // The terminator at rho_t = 1 - gap / r: d = -lz sqrt(1 / rho_t^2 - 1).
    const double rho_t = 1 - gap / r;
    const double d = -lz * std::sqrt(1 / (rho_t * rho_t) - 1);
    for (const auto& [ambient, backdrop] : {std::pair{0.0, 0.03}, std::pair{0.01, 0.3}}) {
      const double t0 = r - 8;
      const std::vector<double> p =
          UnlitRimProfile(r, d, lz, ambient, backdrop, sigma, t0, 65, 0.0, 1);
      const auto edge = model.LocateUnlitEdge(p, t0, 0.25, r + 0.4, 2.0, 4.0, 1.3 * gap);
      ASSERT_TRUE(edge) << "gap " << gap << " backdrop " << backdrop;
      EXPECT_NEAR(edge->edge, r, 0.06) << "gap " << gap << " backdrop " << backdrop;
      EXPECT_GE(edge->rim_z, 20.0) << "gap " << gap << " backdrop " << backdrop;
      const double lit = model.LocateEdge(p, t0, 0.25, r + 0.4, 2.0, 4.0);
      if (backdrop < 0.1) worst_lit_on_dim = std::max(worst_lit_on_dim, std::abs(lit - r));
      std::printf(
          "gap %.1f backdrop %.2f: with the band %+.3f px (band %.2f px), lit model %+.3f px\n",
          gap,
          backdrop,
          edge->edge - r,
          edge->gap,
          lit - r);
    }
  }
}

// With pixel noise (0.004, as the detector's renders have) the edge scatters
// but stays on the rim, and a step of 0.02 stands out (RimZ at least
// kMinRimZ, 5) on most rays: those are the ones the detector keeps.
TEST(EdgeModel, AnUnlitRimInNoiseStaysOnTheRim) {
  const double sigma = std::sqrt(1.0 + 1.0 / 12 + 1.0 / 6);
  const EdgeModel model(sigma);
  const double r = 60, lz = 0.95, gap = 1.5;
  const double rho_t = 1 - gap / r;
  const double d = -lz * std::sqrt(1 / (rho_t * rho_t) - 1);
  double sum = 0, sum2 = 0;
  int n = 0;
  for (uint32_t seed = 1; seed <= 80; ++seed) {
    const double t0 = r - 8;
    const std::vector<double> p = UnlitRimProfile(r, d, lz, 0.01, 0.03, sigma, t0, 65, 0.004, seed);
    const auto edge = model.LocateUnlitEdge(p, t0, 0.25, r, 2.0, 4.0, gap);
    if (!edge || edge->rim_z < 5.0) continue;
    sum += edge->edge - r;
    sum2 += (edge->edge - r) * (edge->edge - r);
    ++n;
  }
  const double mean = sum / n, spread = std::sqrt(sum2 / n - mean * mean);
  std::printf("80 noisy unlit rims, %d kept: edge %+.3f +- %.3f px\n", n, mean, spread);
  EXPECT_GE(n, 48);
  // Unbiased: the mean within 3 standard errors of the rim.
  EXPECT_LE(std::abs(mean), 3 * spread / std::sqrt(double(n)));
  EXPECT_LT(spread, 0.7);
}

}  // namespace
}  // namespace ctfit
