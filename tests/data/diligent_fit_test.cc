// Fits of the DiLiGenT ball (../shared/data/diligent_ball, see its README):
// the joint fit, cross-validation between halves of the capture, and fitted
// light directions against the calibrated ones. Skips, saying why, when the
// data are absent.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "ctfit/detect/light_estimate.h"
#include "ctfit/detect/sphere_detector.h"
#include "ctfit/fit/fit_material.h"
#include "ctfit/fit/prediction.h"
#include "ctfit/image/image_io.h"
#include "ctfit/util/vectors_file.h"

namespace ctfit {
namespace {

const std::string kDir = std::string(CTFIT_SHARED_DATA) + "/diligent_ball";

// The capture as `ctfit fit --dataset` reads it.
std::vector<Observation> LoadDiligent() {
  const auto names = ReadLines(kDir + "/filenames.txt");
  const auto lights = ReadVectorsFile(kDir + "/light_directions.txt");
  const auto intensities = ReadVectorsFile(kDir + "/light_intensities.txt");
  ReadOptions linear;
  linear.colorspace = Colorspace::kLinear;
  const Circle circle = SphereFromMask(ReadImage(kDir + "/mask.png", linear)).circle;
  std::vector<Observation> out;
  for (size_t k = 0; k < names.size(); ++k) {
    Observation o;
    o.image = std::make_shared<Image>(ReadImage(kDir + "/" + names[k]));
    o.sphere = circle;
    o.light = lights[k];
    o.intensity = intensities[k];
    o.label = names[k];
    out.push_back(o);
  }
  return out;
}

// eta is not determined by this capture (its lights are within about 30
// degrees of the view, so F(n.l) barely varies where the sharp highlight is:
// the cost changes by 0.05% between eta 1.05 and 3). The fits hold it at a
// plastic's 1.5, as the fit's own warning advises.
FitOptions Held() {
  FitOptions options;
  options.fixed[kParamEta] = 1.5;
  return options;
}

class DiligentFit : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!std::filesystem::exists(kDir + "/filenames.txt")) GTEST_SKIP() << kDir << " is absent";
    if (observations_.empty()) observations_ = LoadDiligent();
  }
  static std::vector<Observation> observations_;
};
std::vector<Observation> DiligentFit::observations_;

TEST_F(DiligentFit, JointFitConvergesWithFiniteSigmasAndAPlausibleMaterial) {
  ASSERT_EQ(observations_.size(), 24u);
  const FitResult r = FitMaterial(observations_, Held());
  ASSERT_TRUE(r.usable) << r.termination;
  EXPECT_EQ(r.termination, "convergence");
  ASSERT_TRUE(r.covariance_ok);
  for (int i = 0; i < kNumMaterialParameters; ++i)
    EXPECT_TRUE(std::isfinite(r.sigma[i])) << MaterialParameterName(i);
  // A sharp plastic highlight: small m, a weak specular, F0 of a plastic.
  EXPECT_LT(r.material.m, 0.05);
  EXPECT_GT(r.material.ks.x(), 0.0);
  const double f0 = std::pow((r.material.eta - 1) / (r.material.eta + 1), 2);
  EXPECT_GE(f0, 0.02);
  EXPECT_LE(f0, 0.08);
  // The ball is red-brown: kd redder than it is blue.
  EXPECT_GT(r.material.kd.x(), 1.3 * r.material.kd.z());
  for (int c = 0; c < 3; ++c) EXPECT_LT(r.sigma[kParamKdR + c], 0.01 * r.material.kd[c]);
}

// "ks is neutral" measured, not assumed: with ks free per channel. A
// dielectric's highlight has the light's color, which dividing by the
// calibrated intensities makes white. Measured: ks (0.0220, 0.0174, 0.0193),
// ratios to their mean 1.13, 0.89, 0.99, each with sigma near 1e-5: the
// channels' highlights differ by more than the noise explains, but far less
// than a metal's (gold-like 0.9, 0.6, 0.25: ratios 1.55, 1.03, 0.43). The
// highlight's core is mostly clipped (21 of its 128 core pixels are
// unsaturated; the fit warns), so each channel's ks rests on the core's
// shoulder and on lower bounds; the calibration's channel order is right
// (read as B, G, R the joint fit's rmse rises from 0.0104 to 0.0112).
// Left to decide for itself, the fit finds eta undetermined (its lights are
// half a degree uncertain and lie near the view) and holds it at its prior,
// in the iterations an eta-held fit takes: not the 40 iterations of eta
// crawling to its bound (1.01) with ks 31.5.
TEST_F(DiligentFit, EtaLeftFreeIsFoundUndeterminedAndHeldAtItsPrior) {
  const FitResult r = FitMaterial(observations_, FitOptions{});
  std::printf(
      "eta decision: chi2 %.3g (eta 1.2) / %.3g (eta 3), sigma_r %.3g; %d iterations, %.2f s; ks "
      "F(c) %.5g +- %.2g\n",
      r.eta_decision.chi2_low,
      r.eta_decision.chi2_high,
      r.eta_decision.sigma_r,
      r.iterations,
      r.seconds,
      r.specular_reflectance.x(),
      r.specular_reflectance_sigma.x());
  ASSERT_TRUE(r.converged);
  EXPECT_FALSE(r.eta_decision.determined);
  EXPECT_EQ(r.status[kParamEta], ParameterStatus::kPrior);
  EXPECT_EQ(r.status[kParamKs], ParameterStatus::kConditional);
  EXPECT_NEAR(FresnelDielectric(1.0, r.material.eta), 0.04, 1e-12);  // F0 of eta 1.5
  EXPECT_LE(r.iterations, 25);
  EXPECT_GT(r.specular_reflectance_sigma.x(), 0.0);
  EXPECT_LT(r.specular_reflectance_sigma.x(), 0.1 * r.specular_reflectance.x());
}

TEST_F(DiligentFit, KsFittedPerChannelIsNeutral) {
  FitOptions options = Held();
  options.colored_specular = true;
  const FitResult r = FitMaterial(observations_, options);
  ASSERT_TRUE(r.usable) << r.termination;
  ASSERT_TRUE(r.covariance_ok);
  const Eigen::Vector3d ks = r.material.ks;
  std::printf("DiLiGenT ks per channel: %.4f %.4f %.4f (sigma %.2g %.2g %.2g)\n",
              ks.x(),
              ks.y(),
              ks.z(),
              r.sigma[kParamKs],
              r.sigma[kParamKsG],
              r.sigma[kParamKsB]);
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(ks[c] / ks.mean(), 1.0, 0.2) << "channel " << c;
  }
  // The diffuse color is not neutral, so neutrality is not the fit's default.
  EXPECT_GT(r.material.kd.x() / r.material.kd.z(), 1.3);
}

// Fit every other image, predict the rest (and the other way round): the
// material must carry over, relative RMS error at most 1.2x the training one.
TEST_F(DiligentFit, HalfTheImagesPredictTheOtherHalf) {
  for (int parity = 0; parity < 2; ++parity) {
    std::vector<Observation> train, test;
    for (size_t k = 0; k < observations_.size(); ++k)
      (k % 2 == size_t(parity) ? train : test).push_back(observations_[k]);
    const FitResult r = FitMaterial(train, Held());
    ASSERT_TRUE(r.usable);
    const PredictionError on_train = EvaluatePrediction(train, r.material);
    const PredictionError on_test = EvaluatePrediction(test, r.material);
    std::printf("parity %d: train relative rmse %.4f, test %.4f (ratio %.3f)\n",
                parity,
                on_train.relative_rmse,
                on_test.relative_rmse,
                on_test.relative_rmse / on_train.relative_rmse);
    EXPECT_NEAR(on_train.rmse, r.rmse, 1e-3 * r.rmse)
        << "the prediction sees the pixels the fit saw";
    EXPECT_LE(on_test.relative_rmse, 1.2 * on_train.relative_rmse)
        << "parity " << parity << ": train " << on_train.relative_rmse << ", test "
        << on_test.relative_rmse;
  }
}

// --fit-light from the highlights alone: within 2 degrees (median) of the
// calibrated directions.
TEST_F(DiligentFit, FittedLightsAgreeWithTheCalibratedDirections) {
  std::vector<Observation> started = observations_;
  for (Observation& o : started) o.light = EstimateLightDirection(*o.image, o.sphere).direction;
  FitOptions options = Held();
  options.fit_light = true;
  const FitResult r = FitMaterial(started, options);
  ASSERT_TRUE(r.usable);
  std::vector<double> angles;
  for (size_t k = 0; k < observations_.size(); ++k)
    angles.push_back(AngleBetweenDegrees(r.lights[k], observations_[k].light));
  std::nth_element(angles.begin(), angles.begin() + angles.size() / 2, angles.end());
  std::printf("fitted lights: median %.3f deg, max %.3f deg from light_directions.txt\n",
              angles[angles.size() / 2],
              *std::max_element(angles.begin(), angles.end()));
  EXPECT_LE(angles[angles.size() / 2], 2.0);
  EXPECT_LE(*std::max_element(angles.begin(), angles.end()), 4.0);
}

}  // namespace
}  // namespace ctfit

#include "ctfit/detect/highlight.h"

namespace ctfit {
namespace {

// The UW grey ball lit by the lights its chrome twin shows (issue 4): a
// matte-looking material, most of its light diffuse.
TEST(UwGreyFit, LightsFromTheChromeBallGiveAMostlyDiffuseMaterial) {
  const std::string dir = std::string(CTFIT_SHARED_DATA) + "/uw_gray_chrome";
  if (!std::filesystem::exists(dir + "/gray/gray.mask.tga")) GTEST_SKIP() << dir << " is absent";
  ReadOptions linear;
  linear.colorspace = Colorspace::kLinear;
  const Circle grey = SphereFromMask(ReadImage(dir + "/gray/gray.mask.tga", linear)).circle;
  const Circle chrome = SphereFromMask(ReadImage(dir + "/chrome/chrome.mask.tga", linear)).circle;
  std::vector<Observation> observations;
  for (int k = 0; k < 12; ++k) {
    const Image mirror = ReadImage(dir + "/chrome/chrome." + std::to_string(k) + ".tga");
    const auto highlight = FindHighlight(mirror, chrome);
    ASSERT_TRUE(highlight) << "chrome." << k;
    Observation o;
    o.image = std::make_shared<Image>(ReadImage(dir + "/gray/gray." + std::to_string(k) + ".tga"));
    o.sphere = grey;
    o.light = MirrorLightDirection(chrome, highlight->centroid_px);
    o.label = "gray." + std::to_string(k);
    observations.push_back(o);
  }
  FitOptions options;
  options.fixed[kParamEta] =
      1.5;  // not determined by these lights either (the fit warns when free)
  const FitResult r = FitMaterial(observations, options);
  ASSERT_TRUE(r.usable);
  std::printf("UW grey: m %.3f ks %.3f kd (%.3f, %.3f, %.3f), specular share %.3f\n",
              r.material.m,
              r.material.ks.x(),
              r.material.kd.x(),
              r.material.kd.y(),
              r.material.kd.z(),
              r.specular_fraction);
  EXPECT_LT(r.specular_fraction, 0.25);
  // Grey: kd about equal in the three channels.
  EXPECT_LT((r.material.kd.maxCoeff() - r.material.kd.minCoeff()) / r.material.kd.mean(), 0.05);
}

}  // namespace
}  // namespace ctfit
