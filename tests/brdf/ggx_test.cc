#include "ctfit/brdf/ggx.h"

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <cmath>

namespace ctfit {
namespace {

// int D(h) (n.h) dOmega_h over the hemisphere, midpoint rule in
// mu = cos(theta): 2 pi int_0^1 D(mu) mu dmu.
double ProjectedIntegral(double alpha) {
  const int n = 2000000;  // the peak at alpha = 0.05 is about alpha^2 wide in mu
  double sum = 0.0;
  for (int i = 0; i < n; ++i) {
    const double mu = (i + 0.5) / n;
    sum += GgxD(mu, alpha) * mu;
  }
  return 2 * M_PI * sum / n;
}

TEST(Ggx, PeaksAtOneOverPiAlphaSquaredAlongTheNormal) {
  for (double alpha : {0.01, 0.1, 0.5, 1.0}) {
    EXPECT_NEAR(GgxD(1.0, alpha), 1.0 / (M_PI * alpha * alpha), 1e-12 / (alpha * alpha)) << alpha;
  }
}

TEST(Ggx, MatchesHandWorkedValue) {
  // n.h = cos 30 deg, alpha = 0.5: (n.h)^2 (alpha^2 - 1) + 1 = 0.75 (-0.75) + 1
  // = 0.4375; D = 0.25 / (pi 0.4375^2) = 0.25 / 0.6013205 = 0.4157517.
  EXPECT_NEAR(GgxD(std::sqrt(3.0) / 2, 0.5), 0.4157517, 1e-7);
}

TEST(Ggx, IsUniformAtAlphaOne) {
  for (double c : {0.01, 0.3, 0.7, 1.0}) EXPECT_NEAR(GgxD(c, 1.0), 1.0 / M_PI, 1e-15) << c;
}

TEST(Ggx, ProjectedIntegralIsOne) {
  for (double alpha : {0.05, 0.2, 0.5, 1.0}) {
    EXPECT_NEAR(ProjectedIntegral(alpha), 1.0, 1e-6) << alpha;
  }
}

TEST(Ggx, IsZeroBelowTheHorizon) {
  EXPECT_EQ(GgxD(0.0, 0.3), 0.0);
  EXPECT_EQ(GgxD(-0.5, 0.3), 0.0);
}

TEST(Ggx, JetDerivativesAreFiniteAtThePeak) {
  using J = ceres::Jet<double, 2>;
  const J d = GgxD(J(1.0, 0), J(0.2, 1));
  EXPECT_NEAR(d.a, 1.0 / (M_PI * 0.04), 1e-12);
  EXPECT_TRUE(d.v.allFinite());
  // dD/dalpha at n.h = 1 is -2 / (pi alpha^3).
  EXPECT_NEAR(d.v[1], -2.0 / (M_PI * 0.008), 1e-9);
}

}  // namespace
}  // namespace ctfit
