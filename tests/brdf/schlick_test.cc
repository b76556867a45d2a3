#include "ctfit/brdf/schlick.h"

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <cmath>

#include "ctfit/brdf/fresnel.h"

namespace ctfit {
namespace {

TEST(Schlick, IsF0AtNormalIncidenceAndOneAtGrazing) {
  for (double f0 : {0.0, 0.04, 0.5, 1.0}) {
    EXPECT_DOUBLE_EQ(SchlickFresnel(f0, 1.0), f0);
    EXPECT_DOUBLE_EQ(SchlickFresnel(f0, 0.0), 1.0);
  }
}

TEST(Schlick, MatchesHandWorkedValue) {
  // F0 = 0.04, c = 0.5: 0.04 + 0.96 * 0.5^5 = 0.04 + 0.03 = 0.07.
  EXPECT_NEAR(SchlickFresnel(0.04, 0.5), 0.07, 1e-15);
}

TEST(Schlick, ClampsTheCosineToItsDomain) {
  EXPECT_DOUBLE_EQ(SchlickFresnel(0.04, -0.3), 1.0);
  EXPECT_DOUBLE_EQ(SchlickFresnel(0.04, 1.2), 0.04);
}

TEST(Schlick, RisesMonotonicallyFromF0ToOne) {
  double previous = SchlickFresnel(0.04, 1.0);
  for (int deg = 1; deg <= 90; ++deg) {
    const double f = SchlickFresnel(0.04, std::cos(deg * M_PI / 180.0));
    EXPECT_GE(f, previous) << deg << " deg";
    EXPECT_LE(f, 1.0);
    previous = f;
  }
}

TEST(Schlick, StaysWithinFourHundredthsOfTheExactFresnelForGlass) {
  // Its known error for eta = 1.5 peaks near grazing incidence, at about 0.036.
  const double f0 = FresnelNormalIncidence(1.5);
  EXPECT_NEAR(SchlickFresnel(f0, 1.0), FresnelDielectric(1.0, 1.5), 1e-12);
  for (int i = 0; i <= 1000; ++i) {
    const double c = i / 1000.0;
    EXPECT_NEAR(SchlickFresnel(f0, c), FresnelDielectric(c, 1.5), 0.04) << c;
  }
}

TEST(Schlick, JetDerivativeMatchesTheFormula) {
  using J = ceres::Jet<double, 1>;
  // dF/dc = -5 (1 - F0) (1 - c)^4: at F0 = 0.04, c = 0.5, -5 0.96 / 16 = -0.3.
  const J f = SchlickFresnel(J(0.04), J(0.5, 0));
  EXPECT_NEAR(f.v[0], -0.3, 1e-15);
}

}  // namespace
}  // namespace ctfit
