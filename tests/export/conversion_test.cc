// The conversions to other renderers' models (export/conversion.h): the exact
// constant factors, and the fitted parameters' stated mismatch, checked
// against fresh direction pairs.
#include "ctfit/export/conversion.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <stdexcept>
#include <string>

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
    EXPECT_EQ(p.scale, 1.0) << "pi kd is below 1: nothing to scale";
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(p.albedo[c], M_PI * matte.kd[c], 1e-6) << TargetModelName(t);
    EXPECT_LT(p.mismatch, 1e-6) << TargetModelName(t);
  }
}

// A bright material (pi kd and 4 pi ks above 1, as every photo's kd Is and
// ks Is may be) is brought into range by one scale for all channels and
// both layers: nothing above 1, the hue (kd's channel ratios) kept exactly,
// and the picture the same up to that scale.
TEST(Conversion, OneScaleForAllChannelsKeepsTheHue) {
  const Material bright = testing::MakeMaterial(0.25, 1.5, 0.4, {0.62, 0.52, 0.34}, {0, 0, 0});
  for (const TargetModel t : kTargets) {
    const TargetParameters p = ConvertMaterial(bright, t);
    EXPECT_GT(p.scale, 1.0) << TargetModelName(t);
    EXPECT_LE(p.albedo.maxCoeff(), 1.0 + 1e-12) << TargetModelName(t);
    EXPECT_LE(p.specular, 1.0 + 1e-12) << TargetModelName(t);
    EXPECT_NEAR(std::max(p.albedo.maxCoeff(), p.specular), 1.0, 1e-12) << "the smallest scale";
    for (int c = 1; c < 3; ++c)
      EXPECT_NEAR(p.albedo[c] / p.albedo[0], bright.kd[c] / bright.kd[0], 1e-12)
          << TargetModelName(t);
    EXPECT_LT(p.mismatch, 0.15) << TargetModelName(t);
  }
}

// --albedo-scale: a scale at least the automatic one divides by exactly that;
// a smaller one is refused, naming the smallest that fits.
TEST(Conversion, HandScaleDividesOrIsRefused) {
  const Material bright = testing::MakeMaterial(0.3, 1.5, 0.3, {0.5, 0.3, 0.2}, {0, 0, 0});
  const TargetParameters automatic = ConvertMaterial(bright, TargetModel::kRoughPlastic);
  ConversionOptions options;
  options.scale = 2 * automatic.scale;
  const TargetParameters by_hand = ConvertMaterial(bright, TargetModel::kRoughPlastic, options);
  EXPECT_TRUE(by_hand.scale_by_hand);
  EXPECT_DOUBLE_EQ(by_hand.scale, options.scale);
  // Roughplastic's layers do not interact: the same fit, halved.
  EXPECT_NEAR(by_hand.albedo.x(), 0.5 * automatic.albedo.x(), 1e-9);
  EXPECT_NEAR(by_hand.mismatch, automatic.mismatch, 1e-9);
  options.scale = 0.5 * automatic.scale;
  try {
    ConvertMaterial(bright, TargetModel::kRoughPlastic, options);
    ADD_FAILURE() << "a scale that leaves an input above 1 was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("smallest scale that fits"), std::string::npos)
        << e.what();
  }
}

// Per-channel ks (a metal): the targets' scalar layer is fitted at ks's
// luminance and tinted per channel, so the scalar parameters are those of
// the luminance material (up to the scale, which the tinted layer's largest
// channel sets, and which moves the targets' diffuse-specular coupling a
// little), the tint is ks / luminance, and the mismatch stays that of the
// luminance material's conversion (the tint is exact where the specular
// layer is linear in its scale; within 10% measured).
TEST(Conversion, ColoredKsIsTintedLuminance) {
  Material gold = testing::MakeMaterial(0.2, 4.0, 0.5, {0.05, 0.04, 0.02}, {0, 0, 0});
  gold.ks = {0.9, 0.6, 0.25};
  gold.colored_specular = true;
  Material grey = gold;
  grey.SetScalarKs(gold.ks_luminance());
  for (const TargetModel t : kTargets) {
    const TargetParameters colored = ConvertMaterial(gold, t), plain = ConvertMaterial(grey, t);
    EXPECT_NEAR(colored.alpha, plain.alpha, 0.02 * plain.alpha) << TargetModelName(t);
    EXPECT_NEAR(colored.specular * colored.scale,
                plain.specular * plain.scale,
                0.02 * plain.specular * plain.scale)
        << TargetModelName(t);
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

// A metal (per-channel ks) goes to Blender through Metallic 1: its Base
// Color is the highlight's coloured F0, k F0 x tint, with ks's hue, and no
// input above 1.
TEST(Conversion, BlenderTakesAMetalThroughMetallic) {
  Material gold = testing::MakeMaterial(0.15, 4.0, 0.5, {0.05, 0.04, 0.02}, {0, 0, 0});
  gold.ks = {0.9, 0.6, 0.25};
  gold.colored_specular = true;
  const TargetParameters p = ConvertMaterial(gold, TargetModel::kBlenderPrincipled);
  EXPECT_TRUE(p.metallic);
  const Eigen::Vector3d base = p.specular * p.f0 * p.specular_tint;
  EXPECT_LE(base.maxCoeff(), 1.0 + 1e-12);
  for (int c = 1; c < 3; ++c) EXPECT_NEAR(base[c] / base[0], gold.ks[c] / gold.ks[0], 1e-12);
  EXPECT_LT(p.mismatch, 0.25);
  // A dielectric stays one.
  EXPECT_FALSE(ConvertMaterial(testing::MakeMaterial(0.2, 1.5, 0.3, {0.5, 0.3, 0.2}),
                               TargetModel::kBlenderPrincipled)
                   .metallic);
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
  EXPECT_NEAR(p.specular * p.scale, 4 * M_PI * m.ks.x(), 0.2 * 4 * M_PI * m.ks.x());
  // In pictures the diffuse layer dominates, and roughplastic's is dimmed by
  // the interface twice, (1 - F(n.l))(1 - F(n.v)), most at the rim: what
  // remains of the mismatch is that, not the lobe (7.4% here, GGX's
  // standard_surface 1.2%).
  EXPECT_LT(p.mismatch, 0.1);
}

// The stated mismatch (64-pixel pictures) holds on finer pictures, and the
// conversion is never worse than the exact constant factors.
TEST(Conversion, StatedMismatchHoldsOnFinerPicturesAndIsNoWorseThanExactFactors) {
  const Material materials[] = {
      testing::MakeMaterial(0.1, 1.5, 0.05, {0.2, 0.1, 0.05}, {0, 0, 0}),
      testing::MakeMaterial(0.3, 1.6, 0.03, {0.5, 0.4, 0.3}, {0, 0, 0}),
      testing::MakeMaterial(0.5, 2.0, 0.02, {0.1, 0.3, 0.2}, {0, 0, 0}, FresnelAngle::kHalf)};
  const std::vector<Eigen::Vector3d> lights = DefaultConversionLights();
  for (const Material& m : materials) {
    for (const TargetModel t : kTargets) {
      const TargetParameters p = ConvertMaterial(m, t);
      std::printf(
          "m %.2f eta %.2f ks %.2f -> %-70s alpha %.4f k %.4f scale %.3f mismatch %.4f "
          "(exact factors %.4f)\n",
          m.m,
          m.eta,
          m.ks.x(),
          TargetModelName(t),
          p.alpha,
          p.specular,
          p.scale,
          p.mismatch,
          p.exact_mismatch);
      EXPECT_EQ(p.mismatch_lights, int(lights.size()));
      const double finer = MeasureMismatch(m, p, lights, 160.0);
      EXPECT_NEAR(finer, p.mismatch, 0.05 * p.mismatch + 1e-4) << TargetModelName(t);
      EXPECT_LE(p.mismatch, p.exact_mismatch + 1e-12) << TargetModelName(t);
    }
  }
}

}  // namespace
}  // namespace ctfit
