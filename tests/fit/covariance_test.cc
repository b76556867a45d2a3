// The normal-equation covariance against ceres::Covariance (dense SVD) on a
// problem small enough for the latter.
#include "ctfit/fit/covariance.h"

#include <gtest/gtest.h>

#include "../support/test_scenes.h"
#include "ctfit/fit/parameterization.h"
#include "ctfit/fit/pixel_block_residual.h"

namespace ctfit {
namespace {

TEST(Covariance, MatchesCeresDenseSvdCovariance) {
  const Material truth = testing::MakeMaterial(0.2, 1.7, 0.4, {0.5, 0.3, 0.2});
  RenderOptions o;
  o.width = o.height = 64;
  o.circle = {32, 32, 25};
  o.noise_sigma = 0.01;
  const Observation obs = testing::RenderObservation(truth, o);
  const PixelSamples s = SelectPixels(obs, 0, {});
  // Per-channel ks with nothing held; scalar ks (its material block is the
  // first 9 slots; the tied ks_g, ks_b are held for the covariance, as the
  // fitter holds them); scalar ks with eta and one ambient held too.
  const std::pair<bool, std::vector<int>> cases[] = {
      {true, {}}, {false, {}}, {false, {kParamEta, kParamAmbientG}}};
  for (const auto& [colored, fixed] : cases) {
    const Parameterization param(s.v_dot_h, true, true, colored);
    const int n = param.NumVariables();
    MaterialVector x = param.FromMaterial(truth.ToVector());
    ceres::Problem problem;
    for (size_t b = 0; b < s.size(); b += 100) {
      problem.AddResidualBlock(
          PixelBlockResidual::Create(
              {&s, b, std::min(s.size(), b + 100), FresnelAngle::kIncidence, param}),
          nullptr,
          x.data());
    }
    if (!fixed.empty()) problem.SetManifold(x.data(), new ceres::SubsetManifold(n, fixed));
    std::vector<int> held = fixed;
    for (int i = n; i < kNumMaterialParameters; ++i) held.push_back(i);
    const VariableCovariance ours = ComputeVariableCovariance(problem, x.data(), held, 2);
    ASSERT_TRUE(ours.ok);
    ceres::Covariance::Options options;
    options.algorithm_type = ceres::DENSE_SVD;
    ceres::Covariance reference(options);
    const std::vector<std::pair<const double*, const double*>> blocks = {{x.data(), x.data()}};
    ASSERT_TRUE(reference.Compute(blocks, &problem));
    std::vector<double> c(size_t(n) * n);
    reference.GetCovarianceBlock(x.data(), x.data(), c.data());
    for (int i = 0; i < kNumMaterialParameters; ++i) {
      for (int j = 0; j < kNumMaterialParameters; ++j) {
        if (i >= n || j >= n) {
          EXPECT_EQ(ours.covariance(i, j), 0.0) << i << "," << j;  // not variables
          continue;
        }
        const double want = c[i * n + j];
        const double scale = std::sqrt(c[i * n + i] * c[j * n + j]);
        EXPECT_NEAR(ours.covariance(i, j), want, 1e-8 * scale + 1e-300) << i << "," << j;
      }
    }
  }
}

TEST(Covariance, ReportsRankDeficiencyInsteadOfInventingSigmas) {
  // Half Fresnel, one light: F is constant, eta is not determined.
  const Material truth = testing::MakeMaterial(
      0.2, 1.7, 0.4, {0.5, 0.3, 0.2}, {0.01, 0.01, 0.01}, FresnelAngle::kHalf);
  RenderOptions o;
  o.width = o.height = 64;
  o.circle = {32, 32, 25};
  const Observation obs = testing::RenderObservation(truth, o);
  const PixelSamples s = SelectPixels(obs, 0, {});
  const Parameterization param(s.v_dot_h, true, true);
  MaterialVector x = param.FromMaterial(truth.ToVector());
  ceres::Problem problem;
  problem.AddResidualBlock(
      PixelBlockResidual::Create({&s, 0, s.size(), FresnelAngle::kHalf, param}), nullptr, x.data());
  // Scalar ks: the tied slots are not in the block; the deficiency is eta's.
  const std::vector<int> tied = {kParamKsG, kParamKsB};
  EXPECT_FALSE(ComputeVariableCovariance(problem, x.data(), tied, 1).ok);
  // Control: the same problem under incidence Fresnel is determined.
  ceres::Problem determined;
  const Material lit = testing::MakeMaterial(0.2, 1.7, 0.4, {0.5, 0.3, 0.2}, {0.01, 0.01, 0.01});
  const PixelSamples t = SelectPixels(testing::RenderObservation(lit, o), 0, {});
  MaterialVector y = param.FromMaterial(lit.ToVector());
  determined.AddResidualBlock(
      PixelBlockResidual::Create({&t, 0, t.size(), FresnelAngle::kIncidence, param}),
      nullptr,
      y.data());
  EXPECT_TRUE(ComputeVariableCovariance(determined, y.data(), tied, 1).ok);
}

}  // namespace
}  // namespace ctfit
