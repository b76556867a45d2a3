// The conversions to other renderers' models (export/conversion.h): the exact
// constant factors, and the fitted parameters' stated mismatch, checked
// against fresh direction pairs.
#include "ctfit/export/conversion.h"

#include <gtest/gtest.h>

#include <cstdio>

#include "../support/test_scenes.h"

namespace ctfit {
namespace {

const TargetModel kTargets[] = {
    TargetModel::kGltf, TargetModel::kStandardSurface, TargetModel::kRoughPlastic};

// Without a specular term ctfit is Lambert with albedo pi kd, which every
// target represents exactly (its specular weight fitted to 0).
TEST(Conversion, LambertIsExactWithAlbedoPiKd) {
  const Material matte = testing::MakeMaterial(0.3, 1.5, 0.0, {0.2, 0.1, 0.05}, {0, 0, 0});
  for (const TargetModel t : {TargetModel::kGltf, TargetModel::kStandardSurface}) {
    const TargetParameters p = ConvertMaterial(matte, t);
    EXPECT_NEAR(p.specular, 0.0, 1e-6) << TargetModelName(t);
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(p.albedo[c], M_PI * matte.kd[c], 1e-6) << TargetModelName(t);
    EXPECT_LT(p.mismatch, 1e-6) << TargetModelName(t);
  }
}

// Per-channel ks (a metal): the targets' scalar layer is fitted at ks's
// luminance and tinted per channel, so the scalar parameters are those of
// the luminance material, the tint is ks / luminance, and the mismatch stays
// that of the luminance material's conversion (the tint is exact where the
// specular layer is linear in its scale; within 10% measured).
TEST(Conversion, ColoredKsIsTintedLuminance) {
  Material gold = testing::MakeMaterial(0.2, 4.0, 0.5, {0.05, 0.04, 0.02}, {0, 0, 0});
  gold.ks = {0.9, 0.6, 0.25};
  gold.colored_specular = true;
  Material grey = gold;
  grey.SetScalarKs(gold.ks_luminance());
  for (const TargetModel t : kTargets) {
    const TargetParameters colored = ConvertMaterial(gold, t), plain = ConvertMaterial(grey, t);
    EXPECT_DOUBLE_EQ(colored.alpha, plain.alpha) << TargetModelName(t);
    EXPECT_DOUBLE_EQ(colored.specular, plain.specular) << TargetModelName(t);
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(colored.specular_tint[c], gold.ks[c] / gold.ks_luminance(), 1e-12)
          << TargetModelName(t);
      EXPECT_EQ(plain.specular_tint[c], 1.0);
    }
    std::printf("%-70s colored mismatch %.4f, luminance material %.4f\n",
                TargetModelName(t),
                colored.mismatch,
                plain.mismatch);
    EXPECT_LT(colored.mismatch, 1.1 * plain.mismatch + 0.01) << TargetModelName(t);
  }
}

// The specular lobe: with the same distribution (Mitsuba's Beckmann,
// alpha = m) and the Fresnel cosine ctfit's half variant uses, only Smith
// against Blinn's G differs: the fitted specular scale is near 4 pi ks.
TEST(Conversion, BeckmannTargetKeepsAlphaAndFourPiKs) {
  const Material m =
      testing::MakeMaterial(0.2, 1.5, 0.05, {0.2, 0.1, 0.05}, {0, 0, 0}, FresnelAngle::kHalf);
  const TargetParameters p = ConvertMaterial(m, TargetModel::kRoughPlastic);
  EXPECT_DOUBLE_EQ(p.alpha, m.m);
  // (Smith G loses energy at grazing angles that Blinn G keeps; the fitted
  // scale makes up for it, 16% here.)
  EXPECT_NEAR(p.specular, 4 * M_PI * m.ks.x(), 0.2 * 4 * M_PI * m.ks.x());
  // Same distribution: closer than GGX gets.
  EXPECT_LT(p.mismatch, ConvertMaterial(m, TargetModel::kStandardSurface).mismatch);
}

TEST(Conversion, StatedMismatchHoldsOnFreshDirections) {
  const Material materials[] = {
      testing::MakeMaterial(0.1, 1.5, 0.05, {0.2, 0.1, 0.05}, {0, 0, 0}),
      testing::MakeMaterial(0.3, 1.6, 0.03, {0.5, 0.4, 0.3}, {0, 0, 0}),
      testing::MakeMaterial(0.5, 2.0, 0.02, {0.1, 0.3, 0.2}, {0, 0, 0}, FresnelAngle::kHalf)};
  for (const Material& m : materials) {
    for (const TargetModel t : kTargets) {
      const TargetParameters p = ConvertMaterial(m, t);
      std::printf("m %.2f eta %.2f ks %.2f -> %-70s alpha %.4f k %.4f albedo %.3f mismatch %.4f\n",
                  m.m,
                  m.eta,
                  m.ks.x(),
                  TargetModelName(t),
                  p.alpha,
                  p.specular,
                  p.albedo.x(),
                  p.mismatch);
      for (unsigned seed : {7u, 8u}) {
        const double fresh = MeasureMismatch(m, p, 200000, seed);
        EXPECT_NEAR(fresh, p.mismatch, 0.1 * p.mismatch + 1e-4)
            << TargetModelName(t) << " seed " << seed << " m " << m.m;
      }
      // A fitted conversion is not worse than the unfitted constant factors.
      TargetParameters plain = p;
      plain.alpha = t == TargetModel::kRoughPlastic ? m.m : m.m;
      plain.specular = 4 * M_PI * m.ks.x();
      plain.albedo = M_PI * m.kd;
      EXPECT_LE(p.mismatch, 1.01 * MeasureMismatch(m, plain, 200000, 1)) << TargetModelName(t);
    }
  }
}

}  // namespace
}  // namespace ctfit
