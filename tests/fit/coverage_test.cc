// Are the sigmas honest? Over 50 seeded noisy renders the truth must lie
// within 2 sigma of the estimate in at least 90% of the trials, for every
// parameter (issue 4). A Gaussian estimate would cover it 95.4% of the time.
#include <gtest/gtest.h>

#include <cstdio>

#include "../support/test_scenes.h"
#include "ctfit/fit/fit_material.h"

namespace ctfit {
namespace {

void ExpectHonestSigmas(const Material& truth, bool colored_specular) {
  const Eigen::Vector3d lights[] = {{0.3, 0.4, 1.0}, {-0.5, 0.1, 1.0}};
  constexpr int kTrials = 50;
  std::array<int, kNumMaterialParameters> covered{};
  std::array<double, kNumMaterialParameters> mean_sigma{};
  for (int trial = 0; trial < kTrials; ++trial) {
    std::vector<Observation> observations;
    for (int k = 0; k < 2; ++k) {
      RenderOptions o;
      o.supersamples = 1;  // pixel centres: the model is exact, only the noise is not
      o.width = o.height = 96;
      o.circle = {48.2, 47.9, 38};
      o.light = lights[k];
      o.noise_sigma = 0.01;
      o.seed = uint32_t(1000 + 2 * trial + k);
      observations.push_back(testing::RenderObservation(truth, o));
    }
    FitOptions options;
    options.selection.footprint_samples = 1;
    options.colored_specular = colored_specular;
    options.light_sigma_deg = 0.0;  // the renders' own lights: exact
    const FitResult r = FitMaterial(observations, options);
    ASSERT_TRUE(r.usable && r.covariance_ok) << "trial " << trial;
    // Two lights 35 degrees apart determine eta here: every parameter is
    // fitted (eta at times with a second, distant root that fits alike, which
    // the fit reports as ambiguous; the sigma is of the root it gives).
    for (int i = 0; i < kNumMaterialParameters; ++i) {
      if (!IsNotAParameter(i, colored_specular)) {
        ASSERT_TRUE(r.status[i] == ParameterStatus::kFitted ||
                    r.status[i] == ParameterStatus::kAmbiguous)
            << "trial " << trial << " " << MaterialParameterName(i) << ": "
            << ParameterStatusName(r.status[i]) << " " << ::testing::PrintToString(r.eta_roots)
            << " eta " << r.material.eta << " +- " << r.sigma[kParamEta];
      }
    }
    const MaterialVector want = truth.ToVector(), got = r.material.ToVector();
    for (int i = 0; i < kNumMaterialParameters; ++i) {
      covered[i] += std::abs(got[i] - want[i]) <= 2.0 * r.sigma[i];
      mean_sigma[i] += r.sigma[i] / kTrials;
    }
  }
  for (int i = 0; i < kNumMaterialParameters; ++i) {
    if (IsNotAParameter(i, colored_specular)) continue;  // copies of ks
    std::printf("%-10s covered %2d / %d, mean sigma %.3g\n",
                MaterialParameterName(i, colored_specular),
                covered[i],
                kTrials,
                mean_sigma[i]);
    EXPECT_GE(covered[i], 45) << MaterialParameterName(i, colored_specular);
  }
}

TEST(Uncertainty, TwoSigmaCoversTheTruthInNineOfTenNoisyRenders) {
  ExpectHonestSigmas(testing::MakeMaterial(0.25, 1.6, 0.5, {0.5, 0.3, 0.2}, {0.02, 0.03, 0.01}),
                     false);
}

// The same with ks per channel, on a metal-like material.
TEST(Uncertainty, TwoSigmaCoversTheTruthWithKsPerChannel) {
  Material metal = testing::MakeMaterial(0.25, 3.0, 0.5, {0.1, 0.08, 0.05}, {0.02, 0.03, 0.01});
  metal.ks = {0.8, 0.55, 0.3};
  metal.colored_specular = true;
  ExpectHonestSigmas(metal, true);
}

}  // namespace
}  // namespace ctfit
