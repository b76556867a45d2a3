#include "ctfit/brdf/cook_torrance.h"

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace ctfit {
namespace {

using Vec3 = Eigen::Vector3d;

Vec3 RandomHemisphere(std::mt19937& rng) {
  std::normal_distribution<double> g;
  Vec3 d(g(rng), g(rng), g(rng));
  d.normalize();
  if (d.z() < 0) d.z() = -d.z();
  return d;
}

// f = ks S / (n.l) = ks F D G / ((n.l)(n.v)), the BRDF the lecture's S implies.
double Brdf(const Vec3& n, const Vec3& l, const Vec3& v, double m, double eta, FresnelAngle a) {
  const auto c = ComputeShadingCosines<double>(n, l, v);
  return CookTorranceS(c, m, eta, a) / c.n_dot_l;
}

TEST(CookTorrance, HalfVariantBrdfIsReciprocal) {
  std::mt19937 rng(7);
  const Vec3 n(0, 0, 1);
  for (int i = 0; i < 2000; ++i) {
    const Vec3 l = RandomHemisphere(rng), v = RandomHemisphere(rng);
    const double f_lv = Brdf(n, l, v, 0.3, 1.7, FresnelAngle::kHalf);
    const double f_vl = Brdf(n, v, l, 0.3, 1.7, FresnelAngle::kHalf);
    EXPECT_NEAR(f_lv, f_vl, 1e-12 * std::max(1.0, f_lv));
  }
}

TEST(CookTorrance, IncidenceVariantBrdfIsNotReciprocal) {
  // With c = n.l the Fresnel factor depends on which direction is the light:
  // a documented property of the lecture's variant, not a bug.
  const Vec3 n(0, 0, 1);
  const Vec3 l = Vec3(0.8, 0, 0.6).normalized(), v = Vec3(-0.2, 0, 1).normalized();
  EXPECT_GT(std::abs(Brdf(n, l, v, 0.3, 1.7, FresnelAngle::kIncidence) -
                     Brdf(n, v, l, 0.3, 1.7, FresnelAngle::kIncidence)),
            1e-6);
}

TEST(CookTorrance, MatchesHandWorkedValueAtMirrorDirection) {
  // n = l = v = h: F = F0 = 0.04 (eta 1.5), D = 1/m^2 = 25 (m 0.2), G = 1, n.v = 1:
  // S = 1. I = ambient + kd + ks S = 0.01 + 0.5 + 0.3 = 0.81.
  const Vec3 n(0, 0, 1);
  const auto c = ComputeShadingCosines<double>(n, n, n);
  const double s = CookTorranceS(c, 0.2, 1.5, FresnelAngle::kIncidence);
  EXPECT_NEAR(s, 1.0, 1e-12);
  EXPECT_NEAR(CookTorranceChannel(DiffuseCosine(c), s, 0.3, 0.5, 0.01, 1.0), 0.81, 1e-12);
}

TEST(CookTorrance, MatchesHandWorkedValueOffSpecular) {
  // l = (0, sin 40, cos 40), v = (0,0,1): h at 20 deg; n at 10 deg tilted the
  // same way: n.h = cos 10, n.l = cos 30, n.v = cos 10, h.l = cos 20.
  const double r = M_PI / 180;
  const Vec3 n(0, std::sin(10 * r), std::cos(10 * r));
  const Vec3 l(0, std::sin(40 * r), std::cos(40 * r));
  const Vec3 v(0, 0, 1);
  const auto c = ComputeShadingCosines<double>(n, l, v);
  EXPECT_NEAR(c.n_dot_h, std::cos(10 * r), 1e-12);
  EXPECT_NEAR(c.n_dot_l, std::cos(30 * r), 1e-12);
  EXPECT_NEAR(c.v_dot_h, std::cos(20 * r), 1e-12);
  // m = 0.3, eta = 1.5, incidence: F(cos 30) = 0.0415226 (fresnel.h formula),
  // D = exp(-tan^2(10)/0.09)/(0.09 cos^4 10) = 0.7078962 / 0.0846542 = 8.36221
  // G = min(1, 2 cos10 cos30/cos20, 2 cos10 cos10/cos20) = 1.
  const double tan2 = std::pow(std::tan(10 * r), 2);
  const double d = std::exp(-tan2 / 0.09) / (0.09 * std::pow(std::cos(10 * r), 4));
  const double f = FresnelDielectric(std::cos(30 * r), 1.5);
  const double expected = f * d * 1.0 / std::cos(10 * r);
  EXPECT_NEAR(CookTorranceS(c, 0.3, 1.5, FresnelAngle::kIncidence), expected, 1e-12);
  EXPECT_NEAR(f, 0.0415226, 1e-6);
  EXPECT_NEAR(d, 8.36221, 1e-4);
}

TEST(CookTorrance, GivesNoSpecularWhenLightOrViewIsBehindTheSurface) {
  const Vec3 v(0, 0, 1);
  const Vec3 n = Vec3(1, 0, 0.2).normalized();
  const Vec3 l_behind = Vec3(-1, 0, 0.1).normalized();
  EXPECT_EQ(CookTorranceS(
                ComputeShadingCosines<double>(n, l_behind, v), 0.3, 1.5, FresnelAngle::kIncidence),
            0.0);
  const Vec3 n_away = Vec3(1, 0, -0.1).normalized();
  EXPECT_EQ(
      CookTorranceS(
          ComputeShadingCosines<double>(n_away, Vec3(1, 0, 0), v), 0.3, 1.5, FresnelAngle::kHalf),
      0.0);
  // l = -v: the half vector is undefined.
  EXPECT_EQ(CookTorranceS(
                ComputeShadingCosines<double>(Vec3(0, 0, 1), -v, v), 0.3, 1.5, FresnelAngle::kHalf),
            0.0);
}

TEST(CookTorrance, IsFiniteEverywhereOnTheVisibleSphereIncludingTheRim) {
  const Vec3 v(0, 0, 1);
  std::mt19937 rng(3);
  for (double m : {0.005, 0.02, 0.3, 2.0}) {
    for (double eta : {1.01, 1.5, 100.0}) {
      for (int i = 0; i < 2000; ++i) {
        Vec3 n = RandomHemisphere(rng);
        if (i % 10 == 0) n = Vec3(n.x(), n.y(), 1e-9).normalized();  // the rim
        const Vec3 l = (i % 7 == 0) ? v : RandomHemisphere(rng);
        for (FresnelAngle a : {FresnelAngle::kIncidence, FresnelAngle::kHalf}) {
          const double s = CookTorranceS(ComputeShadingCosines<double>(n, l, v), m, eta, a);
          ASSERT_TRUE(std::isfinite(s)) << m << " " << eta;
          ASSERT_GE(s, 0.0);
        }
      }
    }
  }
}

TEST(CookTorrance, JetDerivativesAreFiniteAtThePeakAndTheRim) {
  using J = ceres::Jet<double, 2>;
  for (double n_dot_h : {1.0, 0.999999, 0.5}) {
    for (double n_dot_v : {1.0, 1e-9}) {
      ShadingCosines<J> c{J(0.7), J(n_dot_v), J(n_dot_h), J(0.9)};
      const J s = CookTorranceS(c, J(0.01, 0), J(1.01, 1), FresnelAngle::kIncidence);
      EXPECT_TRUE(std::isfinite(s.a));
      EXPECT_TRUE(std::isfinite(s.v[0]));
      EXPECT_TRUE(std::isfinite(s.v[1]));
    }
  }
}

}  // namespace
}  // namespace ctfit
