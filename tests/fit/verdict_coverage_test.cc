// Honest measurement on pictures a user would take: 8-bit sRGB renders with
// noise, the sphere found by the detector (its circle's uncertainty goes into
// the sigmas), one light near the view or one at 45 degrees. Over 50 seeded
// renders of each material and light, every parameter the fit calls fitted
// must lie within 2 sigma of the truth in at least 90% of the trials; where it
// holds eta at its prior, the quantity it says is determined, ks F(c), must.
// The lights are the renders' own, so no light uncertainty is assumed. The
// ambient terms keep the unlit side 5 noise sigmas above black: the fit does
// not model values clipped at 0 (an 8-bit file cannot hold the negative
// noise), which biases a dark side's mean upward.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "../support/test_scenes.h"
#include "ctfit/detect/sphere_detector.h"
#include "ctfit/fit/fit_material.h"

namespace ctfit {
namespace {

struct Tally {
  int trials = 0, covered = 0;
  double z2 =
      0.0;  // sum of squared (error / sigma): near 1 per trial when sigmas are honest, not inflated
  void Add(double error, double sigma) {
    ++trials;
    covered += std::abs(error) <= 2.0 * sigma;
    z2 += sigma > 0 ? (error / sigma) * (error / sigma) : 1e30;
  }
};

void ExpectCoverage(const Material& truth, const Eigen::Vector3d& light, const std::string& name) {
  constexpr int kTrials = 50;
  std::array<Tally, kNumMaterialParameters> fitted;
  Tally reflectance;  // ks F(c) where eta is held at its prior
  int prior = 0;
  const MaterialVector want = truth.ToVector();
  for (int trial = 0; trial < kTrials; ++trial) {
    RenderOptions o;
    o.width = o.height = 128;
    o.circle = {64.3 + 0.37 * (trial % 5), 63.6 - 0.29 * (trial % 7), 50.0 + 0.13 * (trial % 3)};
    o.light = light;
    o.noise_sigma = 0.01;
    o.seed = uint32_t(7000 + trial);
    Observation obs = testing::RenderThroughFile(
        truth, o, testing::TempPath(name + std::to_string(trial) + ".png"));
    const std::vector<DetectedSphere> found = DetectSpheres(*obs.image);
    ASSERT_FALSE(found.empty()) << name << " trial " << trial;
    obs.sphere = found.front().circle;
    obs.sphere_covariance = found.front().circle_covariance;
    FitOptions options;
    options.light_sigma_deg = 0.0;
    const FitResult r = FitMaterial({obs}, options);
    ASSERT_TRUE(r.usable && r.covariance_ok && r.converged)
        << name << " trial " << trial << ": usable " << r.usable << ", covariance "
        << r.covariance_ok << ", " << r.termination << " after " << r.iterations << " iterations; "
        << ::testing::PrintToString(r.warnings);
    const MaterialVector got = r.material.ToVector();
    for (int i = 0; i < kNumMaterialParameters; ++i) {
      if (IsNotAParameter(i, false)) continue;
      if (r.status[i] != ParameterStatus::kFitted) continue;
      fitted[i].Add(got[i] - want[i], r.sigma[i]);
      if (i == kParamEta && std::abs(got[i] - want[i]) > 2 * r.sigma[i]) {
        std::printf(
            "  trial %d: eta %.4g +- %.3g (truth %.4g), chi2 at start %.3g / %.3g, at the solution "
            "%.3g / %.3g\n",
            trial,
            got[i],
            r.sigma[i],
            want[i],
            r.eta_decision.chi2_low,
            r.eta_decision.chi2_high,
            r.eta_check.chi2_low,
            r.eta_check.chi2_high);
      }
    }
    if (r.status[kParamEta] == ParameterStatus::kPrior) {
      ++prior;
      EXPECT_EQ(r.status[kParamKs], ParameterStatus::kConditional);
      const double c = r.reference_cosine;
      reflectance.Add(r.specular_reflectance.x() - truth.ks.x() * FresnelDielectric(c, truth.eta),
                      r.specular_reflectance_sigma.x());
    }
  }
  std::printf("%s: eta held at its prior in %d / %d trials\n", name.c_str(), prior, kTrials);
  auto check = [&](const char* what, const Tally& t) {
    if (t.trials == 0) return;
    std::printf("  %-22s fitted in %2d, within 2 sigma in %2d (%.0f%%), RMS error/sigma %.2f\n",
                what,
                t.trials,
                t.covered,
                100.0 * t.covered / t.trials,
                std::sqrt(t.z2 / t.trials));
    EXPECT_GE(t.covered, 0.9 * t.trials) << name << ": " << what;
  };
  for (int i = 0; i < kNumMaterialParameters; ++i) {
    if (!IsNotAParameter(i, false)) check(MaterialParameterName(i, false), fitted[i]);
  }
  check("ks F(c) (eta at prior)", reflectance);
}

const Eigen::Vector3d kNearView(0.12, 0.15, 1.0);
const Eigen::Vector3d kAt45(0.6, 0.35, 0.72);  // 44 degrees from the view

Material Plastic() {
  return testing::MakeMaterial(0.2, 1.5, 0.4, {0.5, 0.3, 0.2}, {0.05, 0.05, 0.05});
}
Material Rough() {
  return testing::MakeMaterial(0.4, 1.8, 0.6, {0.2, 0.4, 0.6}, {0.05, 0.06, 0.05});
}
// A high index with a weak specular weight: the highlight (F0 0.18) peaks
// near 0.75, below the 8-bit clip.
Material Glossy() {
  return testing::MakeMaterial(0.12, 2.5, 0.05, {0.15, 0.15, 0.1}, {0.05, 0.05, 0.05});
}

TEST(Verdicts, DetectedSrgbPlasticLightNearTheView) {
  ExpectCoverage(Plastic(), kNearView, "plastic_near");
}
TEST(Verdicts, DetectedSrgbPlasticLightAt45) { ExpectCoverage(Plastic(), kAt45, "plastic_45"); }
TEST(Verdicts, DetectedSrgbRoughLightNearTheView) {
  ExpectCoverage(Rough(), kNearView, "rough_near");
}
TEST(Verdicts, DetectedSrgbRoughLightAt45) { ExpectCoverage(Rough(), kAt45, "rough_45"); }
TEST(Verdicts, DetectedSrgbGlossyLightNearTheView) {
  ExpectCoverage(Glossy(), kNearView, "glossy_near");
}
TEST(Verdicts, DetectedSrgbGlossyLightAt45) { ExpectCoverage(Glossy(), kAt45, "glossy_45"); }

}  // namespace
}  // namespace ctfit
