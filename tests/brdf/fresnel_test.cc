// Fresnel: reference values worked out by hand and against the textbook
// s/p-polarized Fresnel equations (Born & Wolf, Principles of Optics, 1.5.2).
#include "ctfit/brdf/fresnel.h"

#include <gtest/gtest.h>

#include <cmath>

namespace ctfit {
namespace {

double Radians(double degrees) { return degrees * M_PI / 180.0; }

// The mean of the s- and p-polarized reflectances, with Snell's law
// sin(t) = sin(i) / eta: an independent form of the same physics.
double FresnelFromPolarized(double cos_i, double eta) {
  const double sin_t = std::sqrt(1.0 - cos_i * cos_i) / eta;
  const double cos_t = std::sqrt(1.0 - sin_t * sin_t);
  const double rs = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
  const double rp = (cos_t - eta * cos_i) / (cos_t + eta * cos_i);
  return 0.5 * (rs * rs + rp * rp);
}

TEST(Fresnel, EqualsFourPercentAtNormalIncidenceForGlass) {
  EXPECT_NEAR(FresnelDielectric(1.0, 1.5), 0.04, 1e-15);
  EXPECT_NEAR(FresnelNormalIncidence(1.5), 0.04, 1e-15);
}

TEST(Fresnel, EqualsSquaredReflectionCoefficientAtNormalIncidence) {
  for (double eta : {1.01, 1.2, 1.33, 2.0, 4.0, 10.0, 100.0}) {
    const double r = (eta - 1) / (eta + 1);
    EXPECT_NEAR(FresnelDielectric(1.0, eta), r * r, 1e-14) << "eta " << eta;
  }
}

TEST(Fresnel, MatchesHandWorkedValueForEtaTwoAtSixtyDegrees) {
  // c = 0.5, eta = 2: g^2 = 4 + 0.25 - 1 = 3.25, g = 1.8027756;
  // (g-c)^2/(g+c)^2 = 1.3027756^2 / 2.3027756^2 = 0.3200634;
  // (c(g+c)-1)/(c(g-c)+1) = 0.1513878 / 1.6513878 = 0.0916731;
  // F = 0.5 * 0.3200634 * (1 + 0.0916731^2) = 0.1613766.
  EXPECT_NEAR(FresnelDielectric(0.5, 2.0), 0.1613766, 1e-7);
}

TEST(Fresnel, MatchesSpotValuesForEtaTwoAndTen) {
  struct Spot {
    double eta, degrees, f;
  };
  // Evaluated to 16 digits from the formula in fresnel.h and confirmed
  // against the polarized form below.
  const Spot spots[] = {
      {2.0, 0.0, 0.1111111111111111},
      {2.0, 30.0, 0.1129538084456976},
      {2.0, 45.0, 0.1226507600714823},
      {2.0, 60.0, 0.1613765955880558},
      {2.0, 80.0, 0.4273060304237078},
      {2.0, 89.0, 0.9057681156628773},
      {10.0, 0.0, 0.6694214876033058},
      {10.0, 30.0, 0.6677310496536839},
      {10.0, 45.0, 0.6596848972442327},
      {10.0, 60.0, 0.6319066369727563},
      {10.0, 80.0, 0.5031146117789210},
      {10.0, 89.0, 0.7425862375080134},
  };
  for (const Spot& s : spots) {
    const double c = std::cos(Radians(s.degrees));
    EXPECT_NEAR(FresnelDielectric(c, s.eta), s.f, 1e-12) << s.eta << " at " << s.degrees;
    EXPECT_NEAR(FresnelFromPolarized(c, s.eta), s.f, 1e-12) << s.eta << " at " << s.degrees;
  }
}

TEST(Fresnel, AgreesWithPolarizedFresnelEquationsEverywhere) {
  for (double eta : {1.01, 1.1, 1.5, 2.4, 5.0, 40.0}) {
    for (int i = 0; i <= 100; ++i) {
      const double c = std::max(1e-3, i / 100.0);
      EXPECT_NEAR(FresnelDielectric(c, eta), FresnelFromPolarized(c, eta), 1e-12);
    }
  }
}

TEST(Fresnel, RisesToOneAtGrazingIncidence) {
  for (double eta : {1.01, 1.5, 2.0, 10.0, 100.0}) {
    EXPECT_GT(FresnelDielectric(1e-6, eta), 0.99) << eta;
    EXPECT_LE(FresnelDielectric(1e-6, eta), 1.0) << eta;
    EXPECT_NEAR(FresnelDielectric(0.0, eta), FresnelDielectric(kFresnelMinCosine, eta), 1e-15);
  }
}

// Monotone in the angle for moderate indices. Above eta ~ 3.5 the p-polarized
// Brewster minimum makes the unpolarized reflectance dip before it rises (see
// the eta = 10 spot values), so monotonicity is not a property to test there.
TEST(Fresnel, IsMonotoneInAngleForModerateIndices) {
  for (double eta : {1.01, 1.2, 1.5, 2.0, 3.0}) {
    double previous = FresnelDielectric(1.0, eta);
    for (int i = 1; i <= 2000; ++i) {
      const double f = FresnelDielectric(1.0 - i / 2000.0, eta);
      EXPECT_GE(f, previous - 1e-15) << "eta " << eta << " step " << i;
      previous = f;
    }
  }
}

TEST(Fresnel, StaysFiniteAndInUnitIntervalOnAndBeyondItsDomain) {
  for (double eta : {0.5, 0.99, 1.0, 1.0 + 1e-9, 1.01, 100.0}) {
    for (double c : {-1.0, -1e-9, 0.0, 1e-12, 0.3, 1.0, 1.5}) {
      const double f = FresnelDielectric(c, eta);
      EXPECT_TRUE(std::isfinite(f)) << c << " " << eta;
      EXPECT_GE(f, 0.0);
      EXPECT_LE(f, 1.0 + 1e-12);
    }
  }
}

}  // namespace
}  // namespace ctfit
