// The model interface (brdf/model.h) for Cook-Torrance: the same pixel value
// as the formula it wraps, the names and domains the JSON and --fix use, and
// the per-pixel terms both residuals share (fit/pixel_terms.h).
#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <random>

#include "ctfit/brdf/cook_torrance_model.h"
#include "ctfit/fit/pixel_terms.h"
#include "ctfit/material/material.h"

namespace ctfit {
namespace {

using Model = CookTorranceModel;

TEST(CookTorranceModel, ChannelEqualsTheLecturesFormulaBitForBit) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Vector3d n = Eigen::Vector3d(u(rng) - 0.5, u(rng) - 0.5, u(rng)).normalized();
    const Eigen::Vector3d l = Eigen::Vector3d(u(rng) - 0.5, u(rng) - 0.5, u(rng)).normalized();
    const ShadingCosines<double> c = ComputeShadingCosines<double>(n, l, {0, 0, 1});
    MaterialVector p{};
    p[kParamM] = 0.05 + 0.5 * u(rng);
    p[kParamEta] = 1.1 + 3 * u(rng);
    for (int i = kParamKs; i < kNumMaterialParameters; ++i) p[i] = u(rng);
    const FresnelAngle angle = trial % 2 ? FresnelAngle::kHalf : FresnelAngle::kIncidence;
    const auto basis = Model::Basis(c, p.data(), angle);
    const double s = CookTorranceS(c, p[kParamM], p[kParamEta], angle);
    for (int ch = 0; ch < 3; ++ch) {
      const double expected = CookTorranceChannel(
          DiffuseCosine(c), s, p[KsParameter(ch)], p[kParamKdR + ch], p[kParamAmbientR + ch], 1.0);
      EXPECT_EQ(ModelChannel<Model>(basis, p.data(), ch, true), expected);
      // Scalar ks: every channel takes the ks_r slot.
      const double scalar = CookTorranceChannel(
          DiffuseCosine(c), s, p[kParamKs], p[kParamKdR + ch], p[kParamAmbientR + ch], 1.0);
      EXPECT_EQ(ModelChannel<Model>(basis, p.data(), ch, false), scalar);
    }
  }
}

TEST(CookTorranceModel, SlotsCarryTheJsonNamesAndDomains) {
  EXPECT_STREQ(Model::kName, "cook-torrance");
  EXPECT_STREQ(Model::Parameter(kParamM).name, "m");
  EXPECT_STREQ(Model::Parameter(kParamKsB).name, "ks_b");
  EXPECT_EQ(Model::Parameter(kParamM).lower, 0.005);
  EXPECT_EQ(Model::Parameter(kParamEta).upper, 100.0);
  EXPECT_TRUE(std::isinf(Model::Parameter(kParamKdG).upper));
  for (int i = 0; i < Model::kNumParameters; ++i) {
    EXPECT_EQ(MaterialParameterFromName(Model::Parameter(i).name), i);
    EXPECT_EQ(MaterialLowerBound(i), Model::Parameter(i).lower);
  }
  // Every weight slot is named once by OffsetSlot/BasisSlot; m and eta by none.
  std::vector<int> linear;
  for (int c = 0; c < 3; ++c) {
    linear.push_back(Model::OffsetSlot(c));
    for (int k = 0; k < Model::kNumBasis; ++k) linear.push_back(Model::BasisSlot(k, c, true));
  }
  std::sort(linear.begin(), linear.end());
  EXPECT_EQ(linear, (std::vector<int>{2, 3, 4, 5, 6, 7, 8, 9, 10}));
  EXPECT_TRUE(Model::LinearInNormal(Model::kDiffuseTerm));
  EXPECT_FALSE(Model::LinearInNormal(Model::kSpecularTerm));
}

TEST(PixelTerms, FootprintBasisIsTheMeanOfItsSubSamples) {
  PixelSamples s;
  s.v_dot_h = 0.95;
  s.n_dot_l = {0.9};
  s.nz = {0.97};
  s.n_dot_h = {0.99};
  s.footprint_begin = {0, 3};
  s.sub_n_dot_l = {0.8, 0.9, -0.1};
  s.sub_nz = {0.96, 0.97, 0.98};
  s.sub_n_dot_h = {0.97, 0.999, 0.99};
  MaterialVector p{};
  p[kParamM] = 0.2;
  p[kParamEta] = 1.5;
  const auto sub = [&](uint32_t j) { return GivenLightSubCosines(s, j, s.v_dot_h); };
  const auto pixel = [&](size_t i) { return GivenLightCosines(s, i, s.v_dot_h); };
  const auto mean =
      AveragedBasis<Model>(s, 0, p.data(), FresnelAngle::kIncidence, sub, pixel, false);
  double diffuse = 0, specular = 0;
  for (uint32_t j = 0; j < 3; ++j) {
    const auto b = Model::Basis(sub(j), p.data(), FresnelAngle::kIncidence);
    diffuse += b[0] / 3;
    specular += b[1] / 3;
  }
  EXPECT_NEAR(mean[Model::kDiffuseTerm], diffuse, 1e-15);
  EXPECT_NEAR(mean[Model::kSpecularTerm], specular, 1e-15);
  EXPECT_NEAR(mean[Model::kDiffuseTerm], (0.8 + 0.9) / 3, 1e-15);  // the back-facing one counts 0
}

TEST(PixelTerms, CensoredResidualIsOneSidedWithItsSlope) {
  using Jet = ceres::Jet<double, 1>;
  const RobustLoss none;
  // Above a saturated value: no cost, no slope. Below it: as an ordinary pixel.
  const Jet above = FinishResidual(Jet(0.3, 0), true, none, 2.0);
  EXPECT_EQ(above.a, 0.0);
  EXPECT_EQ(above.v[0], 0.0);
  const Jet below = FinishResidual(Jet(-0.3, 0), true, none, 2.0);
  EXPECT_EQ(below.a, -0.6);
  EXPECT_EQ(below.v[0], 2.0);
  const Jet plain = FinishResidual(Jet(0.3, 0), false, none, 2.0);
  EXPECT_EQ(plain.a, 0.6);
  EXPECT_EQ(plain.v[0], 2.0);
}

}  // namespace
}  // namespace ctfit
