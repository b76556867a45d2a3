// Blender 3.4's Principled BSDF (export/blender_principled.h): hand-worked values of each
// term, its symmetries, and pixels of real Blender 3.4.1 Cycles renders.
#include "ctfit/export/blender_principled.h"

#include <gtest/gtest.h>

#include <cmath>

namespace ctfit {
namespace {

const Eigen::Vector3d kN(0, 0, 1);

BlenderPrincipledInputs Inputs(
    Eigen::Vector3d base, double metallic, double specular, double tint, double roughness) {
  BlenderPrincipledInputs p;
  p.base_color = base;
  p.metallic = metallic;
  p.specular = specular;
  p.specular_tint = tint;
  p.roughness = roughness;
  return p;
}

Eigen::Vector3d Direction(double theta_deg, double phi_deg) {
  const double t = theta_deg * M_PI / 180, f = phi_deg * M_PI / 180;
  return {std::sin(t) * std::cos(f), std::sin(t) * std::sin(f), std::cos(t)};
}

// Specular 0.5 is the classic ior 1.5, F0 = 0.04; F0 = 0.08 Specular in general.
TEST(BlenderPrincipled, SpecularInputIsF0Over0_08) {
  EXPECT_NEAR(BlenderSpecularIor(0.5), 1.5, 1e-12);
  for (double s : {0.1, 0.5, 1.0, 8.0})
    EXPECT_NEAR(BlenderFresnelDielectric(1.0, BlenderSpecularIor(s)), 0.08 * s, 1e-12) << s;
  EXPECT_NEAR(BlenderFresnelDielectric(0.0, 1.5), 1.0, 1e-12);  // grazing
}

// Specular 12.5 and above (F0 = 0.08 Specular >= 1, the README's old 51.1)
// has no index: Blender renders F = 1 at every angle, a white GGX lobe, and
// the formula must stay finite there (it was 0/0).
TEST(BlenderPrincipled, SpecularAtOrAboveTwelveAndAHalfIsAWhiteLobe) {
  const Eigen::Vector3d l = Direction(40, 0), v(0, 0, 1);
  const BlenderPrincipledInputs at = Inputs({0.2, 0.2, 0.2}, 0, 12.5, 0, 0.4);
  const BlenderPrincipledInputs above = Inputs({0.2, 0.2, 0.2}, 0, 51.1, 0, 0.4);
  const Eigen::Vector3d a = BlenderPrincipledSpecular(at, kN, l, v);
  const Eigen::Vector3d b = BlenderPrincipledSpecular(above, kN, l, v);
  ASSERT_TRUE(a.allFinite() && b.allFinite());
  EXPECT_GT(a.x(), 0.0);
  // F = 1 for both: the same lobe, white.
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(a[c], b[c], 1e-12 * b[c]);
    EXPECT_NEAR(a[c], a[0], 1e-15);
  }
}

// Light and view along n: FL = FV = 0, so the diffuse is base/pi whatever the roughness;
// h = n, G = 1, l.h = 1 so F = cspec0 = 0.08 Specular, D = 1/(pi alpha^2):
// specular = 0.04 / (4 pi 0.0625) for Specular 0.5, roughness 0.5.
TEST(BlenderPrincipled, NormalIncidenceHandWorked) {
  const auto p = Inputs({0.5, 0.3, 0.2}, 0, 0.5, 0, 0.5);
  const Eigen::Vector3d d = BlenderPrincipledDiffuse(p, kN, kN, kN);
  const Eigen::Vector3d s = BlenderPrincipledSpecular(p, kN, kN, kN);
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(d[c], p.base_color[c] / M_PI, 1e-12);
    EXPECT_NEAR(s[c], 0.04 / (4 * M_PI * 0.0625), 1e-12);
  }
}

// l = v at 60 degrees: FL = FV = 1/32, RR = 2 roughness; with roughness 1,
// f = (1 - 1/64)^2 + 2 (1/16 + (1/32)^2) = 1.0959472..., times cos/pi = 0.5/pi.
TEST(BlenderPrincipled, RetroReflectionHandWorked) {
  const auto p = Inputs({1, 1, 1}, 0, 0, 0, 1.0);
  const Eigen::Vector3d w = Direction(60, 0);
  const double f = std::pow(1 - 1.0 / 64, 2) + 2 * (1.0 / 16 + 1.0 / 1024);
  EXPECT_NEAR(BlenderPrincipledDiffuse(p, kN, w, w)[0], f * 0.5 / M_PI, 1e-12);
  // Roughness 0 at the same angles: (1 - 1/64)^2 only, darker than Lambert.
  const auto smooth = Inputs({1, 1, 1}, 0, 0, 0, 0.0);
  EXPECT_NEAR(
      BlenderPrincipledDiffuse(smooth, kN, w, w)[0], std::pow(63.0 / 64, 2) * 0.5 / M_PI, 1e-12);
}

// Specular Tint divides the base by lum = 0.3 R + 0.6 G + 0.1 B; Metallic mixes to the base.
TEST(BlenderPrincipled, SpecularColorTintAndMetallic) {
  const auto tinted = Inputs({0.2, 0.4, 0.6}, 0, 0.5, 1.0, 0.5);
  const Eigen::Vector3d c = BlenderSpecularColor0(tinted);  // lum 0.36
  EXPECT_NEAR(c[0], 0.04 * 0.2 / 0.36, 1e-12);
  EXPECT_NEAR(c[2], 0.04 * 0.6 / 0.36, 1e-12);
  const auto metal = Inputs({0.9, 0.6, 0.3}, 1.0, 0.5, 0, 0.3);
  EXPECT_NEAR(BlenderSpecularColor0(metal)[1], 0.6, 1e-12);
  EXPECT_EQ(BlenderPrincipledDiffuse(metal, kN, kN, kN), Eigen::Vector3d::Zero());
  // Saturated: Specular 20 cannot push F0 past 1.
  EXPECT_NEAR(BlenderSpecularColor0(Inputs({1, 1, 1}, 0, 20, 0, 0.5))[0], 1.0, 1e-12);
}

// The BRDF f = value/(n.l) is reciprocal, and no term is negative or below the horizon.
TEST(BlenderPrincipled, ReciprocalAndZeroBelowHorizon) {
  const auto p = Inputs({0.5, 0.3, 0.2}, 0.3, 0.7, 0.4, 0.35);
  for (double a : {10.0, 40.0, 75.0})
    for (double b : {0.0, 30.0, 85.0}) {
      const Eigen::Vector3d l = Direction(a, 20), v = Direction(b, 200);
      const Eigen::Vector3d f_lv = BlenderPrincipledReflectance(p, kN, l, v) / l.z();
      const Eigen::Vector3d f_vl = BlenderPrincipledReflectance(p, kN, v, l) / v.z();
      EXPECT_LT((f_lv - f_vl).norm(), 1e-12 * f_lv.norm()) << a << " " << b;
      EXPECT_GE(f_lv.minCoeff(), 0.0);
    }
  EXPECT_EQ(BlenderPrincipledReflectance(p, kN, Direction(100, 0), kN), Eigen::Vector3d::Zero());
  // A roughness below ~0.0178 is a mirror: nothing for a delta light.
  EXPECT_EQ(BlenderPrincipledSpecular(Inputs({1, 1, 1}, 0, 0.5, 0, 0.01), kN, kN, kN),
            Eigen::Vector3d::Zero());
}

// Along the normal ctfit's f (n.l) is kd + ks F0/m^2 (D(0) = 1/m^2, G = 1, F(1) = F0); the
// match must give exactly that, and Specular 2.5133 for ks 0.4 at eta 1.5.
TEST(BlenderPrincipled, NormalIncidenceMatchIsExactAlongTheNormal) {
  const Eigen::Vector3d kd(0.5, 0.3, 0.2);
  const double ks = 0.4, m = 0.25, eta = 1.5;
  const auto p = BlenderPrincipledNormalIncidenceMatch(kd, ks, m, eta);
  EXPECT_NEAR(p.specular, 4 * M_PI * 0.4 * 0.04 / 0.08, 1e-12);
  const Eigen::Vector3d f = BlenderPrincipledReflectance(p, kN, kN, kN);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(f[c], kd[c] + ks * 0.04 / (m * m), 1e-12);
}

// Pixels of Blender 3.4.1 Cycles renders (tests/external/blender, pixel-centre mode:
// filter width 0.01, 1 sample; 128x128, circle (64, 64, 51.2), light (0.3, 0.4, 1), sun
// strength 1), read from its EXRs. Cycles computes in float and jitters by 0.005 px.
struct BlenderPixel {
  int col, row;
  Eigen::Vector3d value;
};

void ExpectPixels(const BlenderPrincipledInputs& p, const std::vector<BlenderPixel>& pixels) {
  const Eigen::Vector3d l = Eigen::Vector3d(0.3, 0.4, 1).normalized();
  for (const BlenderPixel& px : pixels) {
    const double x = (px.col + 0.5 - 64) / 51.2, y = -(px.row + 0.5 - 64) / 51.2;
    const Eigen::Vector3d n(x, y, std::sqrt(1 - x * x - y * y));
    const Eigen::Vector3d f = BlenderPrincipledReflectance(p, n, l, kN);
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(f[c], px.value[c], 1e-3 * px.value[c] + 1e-6) << px.col << "," << px.row;
  }
}

TEST(BlenderPrincipled, MatchesBlender341Renders) {
  ExpectPixels(Inputs({0.5, 0.3, 0.2}, 0, 0.5, 0, 0.5),
               {{64, 64, {0.157749757, 0.100869074, 0.072428726}},
                {70, 55, {0.205431148, 0.143797472, 0.112980627}},
                {40, 90, {0.057301633, 0.034569014, 0.023202704}},
                {100, 64, {0.131349578, 0.079406619, 0.053435136}}});
  ExpectPixels(Inputs({0.5, 0.3, 0.2}, 0, 1.0, 0, 0.2),
               {{64, 64, {0.145528197, 0.088647954, 0.060207821}},
                {70, 55, {2.621041536, 2.559407949, 2.528590918}},
                {80, 40, {0.158504814, 0.095403537, 0.063852899}}});
  ExpectPixels(Inputs({0.9, 0.6, 0.3}, 1.0, 0.5, 0, 0.3),
               {{64, 64, {0.153325826, 0.102220133, 0.051114421}},
                {70, 55, {8.108233452, 5.405642986, 2.703051805}},
                {100, 64, {0.005201583, 0.003467821, 0.001734058}}});
}

}  // namespace
}  // namespace ctfit
