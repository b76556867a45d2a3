#include "ctfit/brdf/beckmann.h"

#include <gtest/gtest.h>

#include <cmath>

namespace ctfit {
namespace {

TEST(Beckmann, PeaksAtOneOverMSquaredAlongTheNormal) {
  for (double m : {0.005, 0.05, 0.2, 0.6, 2.0}) {
    EXPECT_NEAR(BeckmannD(1.0, m), 1.0 / (m * m), 1e-9 / (m * m)) << m;
  }
}

TEST(Beckmann, MatchesHandWorkedValue) {
  // delta = 30 deg, m = 0.3: tan^2 = 1/3, exp(-(1/3)/0.09) = exp(-3.7037037) = 0.0246321;
  // m^2 cos^4 = 0.09 * 0.5625 = 0.050625; D = 0.4865605.
  const double d = BeckmannD(std::cos(M_PI / 6), 0.3);
  EXPECT_NEAR(d, 0.4865605, 1e-6);
}

TEST(Beckmann, FallsMonotonicallyAwayFromTheNormalForSmoothSurfaces) {
  // d/d(delta) ln D = tan(delta) (4 - 2 sec^2(delta) / m^2), negative for all
  // delta when m < 1/sqrt(2); rougher surfaces have their maximum off the normal.
  for (double m : {0.05, 0.2, 0.5, 0.7}) {
    double previous = BeckmannD(1.0, m);
    for (int i = 1; i < 90; ++i) {
      const double d = BeckmannD(std::cos(i * M_PI / 180.0), m);
      EXPECT_LE(d, previous) << "m " << m << " at " << i << " deg";
      previous = d;
    }
  }
}

TEST(Beckmann, ProjectedIntegralIsPiWithoutNormalization) {
  // The lecture's D has no 1/pi: int D cos(delta) dOmega = pi.
  for (double m : {0.1, 0.3, 0.6}) {
    double sum = 0.0;
    const int n = 20000;
    for (int i = 0; i < n; ++i) {
      const double delta = (i + 0.5) * (M_PI / 2) / n;
      sum += BeckmannD(std::cos(delta), m) * std::cos(delta) * std::sin(delta) * 2 * M_PI *
             (M_PI / 2) / n;
    }
    EXPECT_NEAR(sum, M_PI, 1e-6) << m;
  }
}

TEST(Beckmann, IsZeroBelowTheHorizonAndFiniteForTinyRoughness) {
  EXPECT_EQ(BeckmannD(0.0, 0.3), 0.0);
  EXPECT_EQ(BeckmannD(-0.5, 0.3), 0.0);
  for (double c : {1e-12, 1e-3, 0.5, 0.999999, 1.0}) {
    EXPECT_TRUE(std::isfinite(BeckmannD(c, 0.005)));
    EXPECT_TRUE(std::isfinite(BeckmannD(c, 2.0)));
  }
}

}  // namespace
}  // namespace ctfit
