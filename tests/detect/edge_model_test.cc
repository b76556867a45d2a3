// The edge model's blurred sqrt term against an independent integration.
#include "ctfit/detect/edge_model.h"

#include <gtest/gtest.h>

#include <cmath>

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

}  // namespace
}  // namespace ctfit
