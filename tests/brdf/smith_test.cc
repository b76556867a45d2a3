#include "ctfit/brdf/smith.h"

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <cmath>

#include "ctfit/brdf/ggx.h"

namespace ctfit {
namespace {

// Smith G1 for Beckmann without approximation, the form Walter et al. 2007
// approximate in eq. (27): 2 / (1 + erf(a) + exp(-a^2) / (a sqrt(pi))),
// a = 1 / (alpha tan).
double ExactBeckmannSmithG1(double cos_theta, double alpha) {
  const double tan_theta = std::sqrt(1 - cos_theta * cos_theta) / cos_theta;
  const double a = 1 / (alpha * tan_theta);
  return 2 / (1 + std::erf(a) + std::exp(-a * a) / (a * std::sqrt(M_PI)));
}

TEST(SmithGgx, G1IsOneAtNormalIncidence) {
  for (double alpha : {0.01, 0.2, 0.7, 1.0}) EXPECT_DOUBLE_EQ(SmithGgxG1(1.0, alpha), 1.0);
}

TEST(SmithGgx, G1MatchesHandWorkedValue) {
  // n.x = 0.5, alpha = 0.5: sqrt(0.25 + 0.75 * 0.25) = 0.6614378;
  // G1 = 1 / (0.5 + 0.6614378) = 0.8610017.
  EXPECT_NEAR(SmithGgxG1(0.5, 0.5), 0.8610017, 1e-7);
}

TEST(SmithGgx, G1EqualsWaltersTangentForm) {
  for (double alpha : {0.05, 0.3, 1.0}) {
    for (double c : {0.05, 0.4, 0.9}) {
      const double tan2 = (1 - c * c) / (c * c);
      EXPECT_NEAR(SmithGgxG1(c, alpha), 2 / (1 + std::sqrt(1 + alpha * alpha * tan2)), 1e-14);
    }
  }
}

TEST(SmithGgx, G1FallsFromOneToZeroTowardGrazing) {
  for (double alpha : {0.05, 0.3, 1.0}) {
    double previous = 1.0;
    for (int deg = 1; deg <= 90; ++deg) {
      const double g = SmithGgxG1(std::cos(deg * M_PI / 180.0), alpha);
      EXPECT_LE(g, previous) << alpha << " at " << deg << " deg";
      EXPECT_GE(g, 0.0);
      previous = g;
    }
    EXPECT_LT(previous, 1e-6) << alpha;
  }
  EXPECT_EQ(SmithGgxG1(0.0, 0.3), 0.0);
  EXPECT_EQ(SmithGgxG1(-0.2, 0.3), 0.0);
}

TEST(SmithGgx, G1ConservesTheProjectedAreaOfTheMicrosurface) {
  // Smith's G1 is the factor that makes the visible microfacets' projected
  // area equal the macrosurface's: G1(v) int <v.h>+ D(h) dOmega_h = n.v.
  const double alpha = 0.3;
  for (double theta_v : {0.0, 0.6, 1.2}) {
    const double vx = std::sin(theta_v), vz = std::cos(theta_v);
    const int n_theta = 1000, n_phi = 720;
    const double d_theta = (M_PI / 2) / n_theta, d_phi = 2 * M_PI / n_phi;
    double sum = 0.0;
    for (int i = 0; i < n_theta; ++i) {
      const double theta = (i + 0.5) * d_theta;
      for (int j = 0; j < n_phi; ++j) {
        const double phi = (j + 0.5) * d_phi;
        const double v_dot_h = vx * std::sin(theta) * std::cos(phi) + vz * std::cos(theta);
        if (v_dot_h > 0)
          sum += v_dot_h * GgxD(std::cos(theta), alpha) * std::sin(theta) * d_theta * d_phi;
      }
    }
    EXPECT_NEAR(SmithGgxG1(vz, alpha) * sum, vz, 1e-4) << theta_v;
  }
}

TEST(SmithGgx, VisibilityIsTheG1ProductOverFourCosines) {
  for (double alpha : {0.05, 0.3, 1.0}) {
    for (double nl : {0.1, 0.5, 1.0}) {
      for (double nv : {0.2, 0.8}) {
        const double expected = SmithGgxG1(nl, alpha) * SmithGgxG1(nv, alpha) / (4 * nl * nv);
        EXPECT_NEAR(SmithGgxVisibility(nl, nv, alpha), expected, 1e-12 * expected);
      }
    }
  }
}

TEST(SmithGgx, VisibilityIsOneQuarterAtNormalIncidenceAndZeroBelowTheHorizon) {
  EXPECT_DOUBLE_EQ(SmithGgxVisibility(1.0, 1.0, 0.4), 0.25);
  EXPECT_EQ(SmithGgxVisibility(0.0, 0.5, 0.4), 0.0);
  EXPECT_EQ(SmithGgxVisibility(0.5, -0.1, 0.4), 0.0);
}

// Heitz (2014) eq. (99): G2 = 1 / (1 + Lambda(l) + Lambda(v)) with
// Lambda(x) = (sqrt(1 + alpha^2 tan^2) - 1) / 2, so V = G2 / (4 (n.l)(n.v)).
TEST(SmithGgx, HeightCorrelatedVisibilityIsHeitzG2OverFourCosines) {
  auto lambda = [](double c, double alpha) {
    const double tan2 = (1 - c * c) / (c * c);
    return 0.5 * (std::sqrt(1 + alpha * alpha * tan2) - 1);
  };
  for (double alpha : {0.05, 0.3, 1.0}) {
    for (double nl : {0.1, 0.5, 1.0}) {
      for (double nv : {0.2, 0.8}) {
        const double g2 = 1 / (1 + lambda(nl, alpha) + lambda(nv, alpha));
        const double expected = g2 / (4 * nl * nv);
        EXPECT_NEAR(SmithGgxVisibilityHeightCorrelated(nl, nv, alpha), expected, 1e-12 * expected);
      }
    }
  }
  // By hand, alpha 0.5, n.l 0.6, n.v 0.8: 0.5 / (0.6 sqrt(0.73) + 0.8 sqrt(0.52)).
  EXPECT_NEAR(SmithGgxVisibilityHeightCorrelated(0.6, 0.8, 0.5), 0.458914, 1e-6);
  // Correlated masking lets more through than the separable product, except
  // at normal incidence, where both are 1/4.
  EXPECT_GT(SmithGgxVisibilityHeightCorrelated(0.3, 0.4, 0.5), SmithGgxVisibility(0.3, 0.4, 0.5));
  EXPECT_DOUBLE_EQ(SmithGgxVisibilityHeightCorrelated(1.0, 1.0, 0.4), 0.25);
  EXPECT_EQ(SmithGgxVisibilityHeightCorrelated(0.0, 0.5, 0.4), 0.0);
}

TEST(SmithBeckmann, G1IsOneAtNormalIncidenceAndZeroBelowTheHorizon) {
  for (double alpha : {0.01, 0.2, 1.0}) EXPECT_EQ(BeckmannSmithG1(1.0, alpha), 1.0);
  EXPECT_EQ(BeckmannSmithG1(0.0, 0.2), 0.0);
  EXPECT_EQ(BeckmannSmithG1(-0.3, 0.2), 0.0);
}

TEST(SmithBeckmann, G1IsOneWhereTheRationalApproximationEnds) {
  // a = 1 / (alpha tan) >= 1.6: G1 = 1. At alpha = 0.1 that is tan <= 6.25.
  EXPECT_EQ(BeckmannSmithG1(std::cos(std::atan(6.0)), 0.1), 1.0);
  EXPECT_LT(BeckmannSmithG1(std::cos(std::atan(6.5)), 0.1), 1.0);
}

TEST(SmithBeckmann, G1AgreesWithTheExactSmithFunctionToAFewThousandths) {
  for (double alpha : {0.05, 0.2, 0.5, 1.0}) {
    for (int i = 1; i < 1000; ++i) {
      const double c = i / 1000.0;
      EXPECT_NEAR(BeckmannSmithG1(c, alpha), ExactBeckmannSmithG1(c, alpha), 0.004)
          << alpha << " at cos " << c;
    }
  }
}

TEST(SmithBeckmann, JetDerivativesAreFiniteAtNormalIncidence) {
  using J = ceres::Jet<double, 2>;
  const J g = BeckmannSmithG1(J(1.0, 0), J(0.2, 1));
  EXPECT_EQ(g.a, 1.0);
  EXPECT_TRUE(g.v.allFinite());
  const J grazing = BeckmannSmithG1(J(0.1, 0), J(0.5, 1));
  EXPECT_TRUE(grazing.v.allFinite());
}

}  // namespace
}  // namespace ctfit
