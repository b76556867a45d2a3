// What a fit says it measured: verdicts per parameter, the eta decision, the
// circle estimated with the material, and refusals where there is nothing to
// fit (docs/conventions.md, "Verdicts" and "Geometry").
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "../support/test_scenes.h"
#include "ctfit/fit/fit_material.h"
#include "ctfit/fit/fit_summary.h"

namespace ctfit {
namespace {

Observation Filled(float value) {
  Observation o;
  auto image = std::make_shared<Image>(96, 96);
  std::fill(image->rgb.begin(), image->rgb.end(), value);
  o.image = image;
  o.sphere = {48.3, 47.8, 40};
  o.light = {0.3, 0.4, 1.0};
  o.label = "filled";
  return o;
}

bool HasWarning(const FitResult& r, const std::string& words) {
  for (const std::string& w : r.warnings) {
    if (w.find(words) != std::string::npos) return true;
  }
  return false;
}

TEST(NoSignal, BlackConstantAndNanSpheresAreRefused) {
  for (float v : {0.0f, 0.3f, std::numeric_limits<float>::quiet_NaN()}) {
    try {
      FitMaterial({Filled(v)}, {});
      ADD_FAILURE() << "a sphere filled with " << v << " was fitted";
    } catch (const NoSignalError& e) {
      EXPECT_NE(std::string(e.what()).find("no signal on the sphere: nothing to fit"),
                std::string::npos)
          << e.what();
    }
  }
  // Zeros with NaN holes: still nothing.
  Observation holes = Filled(0.0f);
  auto image = std::make_shared<Image>(*holes.image);
  for (size_t i = 0; i < image->rgb.size(); i += 7)
    image->rgb[i] = std::numeric_limits<float>::quiet_NaN();
  holes.image = image;
  EXPECT_THROW(FitMaterial({holes}, {}), NoSignalError);
}

TEST(NoSignal, ANoisyButShadedSphereIsFitted) {
  RenderOptions o = testing::CentreSampledScene({0.3, 0.4, 1.0}, 96);
  o.noise_sigma = 0.02;  // a dim sphere in heavy noise: its shading is still many sigmas
  const Material dim = testing::MakeMaterial(0.3, 1.5, 0.1, {0.15, 0.1, 0.1});
  EXPECT_NO_THROW(FitMaterial({testing::RenderObservation(dim, o)}, {}));
}

TEST(Verdicts, NoConvergenceIsSaidAndMarked) {
  const Material truth = testing::MakeMaterial(0.25, 1.6, 0.5, {0.5, 0.3, 0.2});
  FitOptions options;
  options.selection.footprint_samples = 1;
  options.light_sigma_deg = 0.0;
  options.max_iterations = 1;
  Material wrong = truth;
  wrong.m = 0.05, wrong.eta = 3.0, wrong.SetScalarKs(0.05), wrong.kd = {0.1, 0.1, 0.1};
  options.initial = wrong;
  const FitResult r = FitMaterial(
      {testing::RenderObservation(truth, testing::CentreSampledScene({0.3, 0.4, 1}))}, options);
  EXPECT_FALSE(r.converged);
  EXPECT_TRUE(HasWarning(r, "before converging")) << ::testing::PrintToString(r.warnings);
  EXPECT_NE(FitSummary(r).find("no_convergence"), std::string::npos) << FitSummary(r);
}

// A render the model fits exactly says nothing about bounds, whatever its
// parameters at 0 (no ambient here).
TEST(Verdicts, AnExactRenderRaisesNoBoundWarning) {
  const Material truth = testing::MakeMaterial(0.2, 1.5, 0.4, {0.5, 0.3, 0.2}, {0, 0, 0});
  FitOptions options;
  options.selection.footprint_samples = 1;
  options.light_sigma_deg = 0.0;
  const FitResult r = FitMaterial(
      {testing::RenderObservation(truth, testing::CentreSampledScene({-0.5, 0.2, 1}))}, options);
  EXPECT_TRUE(r.converged);
  EXPECT_FALSE(HasWarning(r, "held at 0")) << ::testing::PrintToString(r.warnings);
  EXPECT_FALSE(HasWarning(r, "bound")) << ::testing::PrintToString(r.warnings);
  for (int i : {int(kParamM), int(kParamEta), int(kParamKs), int(kParamKdR)}) {
    EXPECT_EQ(r.status[i], ParameterStatus::kFitted) << MaterialParameterName(i);
  }
}

// One light half a degree uncertain does not determine eta: it is held at
// the prior, ks is conditional on it, and ks F(c) is measured; the summary
// says so in words and never prints eta with a sigma.
TEST(Verdicts, OneUncertainLightHoldsEtaAtItsPrior) {
  const Material truth = testing::MakeMaterial(0.2, 1.8, 0.4, {0.5, 0.3, 0.2});
  FitOptions options;
  options.selection.footprint_samples = 1;
  const FitResult r = FitMaterial(
      {testing::RenderObservation(truth, testing::CentreSampledScene({-0.5, 0.2, 1}))}, options);
  ASSERT_TRUE(r.eta_decision.tested);
  EXPECT_FALSE(r.eta_decision.determined);
  EXPECT_EQ(r.status[kParamEta], ParameterStatus::kPrior);
  EXPECT_EQ(r.status[kParamKs], ParameterStatus::kConditional);
  EXPECT_EQ(r.material.eta, 1.5);
  const double measured = truth.ks.x() * FresnelDielectric(r.reference_cosine, truth.eta);
  EXPECT_NEAR(r.specular_reflectance.x(), measured, 2 * r.specular_reflectance_sigma.x());
  EXPECT_LT(r.specular_reflectance_sigma.x(), 0.05 * measured);
  const std::string summary = FitSummary(r);
  EXPECT_NE(summary.find("eta 1.5 (prior: not determined by these images)"), std::string::npos)
      << summary;
  EXPECT_NE(summary.find("measured: ks·F("), std::string::npos) << summary;
  // A different prior is held where asked.
  options.eta_prior = 1.8;
  EXPECT_EQ(
      FitMaterial({testing::RenderObservation(truth, testing::CentreSampledScene({-0.5, 0.2, 1}))},
                  options)
          .material.eta,
      1.8);
}

// Two lights far apart and exact determine eta: it is fitted, with a sigma.
TEST(Verdicts, TwoExactLightsDetermineEta) {
  const Material truth = testing::MakeMaterial(0.2, 1.8, 0.4, {0.5, 0.3, 0.2});
  FitOptions options;
  options.selection.footprint_samples = 1;
  options.light_sigma_deg = 0.0;
  std::vector<Observation> pictures;
  for (const Eigen::Vector3d& l : {Eigen::Vector3d(-0.5, 0.2, 1), Eigen::Vector3d(0.7, 0.1, 0.7)}) {
    pictures.push_back(testing::RenderObservation(truth, testing::CentreSampledScene(l)));
  }
  const FitResult r = FitMaterial(pictures, options);
  EXPECT_TRUE(r.eta_decision.determined);
  EXPECT_EQ(r.status[kParamEta], ParameterStatus::kFitted);
  EXPECT_NEAR(r.material.eta, 1.8, 1e-3);
}

// The circle is estimated with the material: a measured circle 0.25 px off
// (inside its stated sigma) comes back to the truth, and the material with it.
TEST(Geometry, AnOffCircleIsEstimatedBackFromThePixels) {
  const Material truth = testing::MakeMaterial(0.2, 1.5, 0.4, {0.5, 0.3, 0.2});
  const RenderOptions scene = testing::CentreSampledScene({0.3, 0.4, 1}, 160);
  Observation o = testing::RenderObservation(truth, scene);
  o.sphere = {scene.circle.cx_px + 0.2, scene.circle.cy_px - 0.15, scene.circle.radius_px - 0.25};
  o.sphere_covariance = Eigen::Matrix3d::Identity() * 0.3 * 0.3;
  FitOptions options;
  options.selection.footprint_samples = 1;
  options.light_sigma_deg = 0.0;
  options.fixed[kParamEta] = 1.5;
  const FitResult r = FitMaterial({o}, options);
  ASSERT_EQ(r.circles.size(), 1u);
  const Circle& c = r.circles[0];
  std::printf(
      "circle back to (%.4f, %.4f) r %.4f from 0.2/-0.15/-0.25 off (sigma %.3g, %.3g, %.3g), %d "
      "rounds; "
      "ks %.5f\n",
      c.cx_px - scene.circle.cx_px,
      c.cy_px - scene.circle.cy_px,
      c.radius_px - scene.circle.radius_px,
      r.circle_sigma[0].x(),
      r.circle_sigma[0].y(),
      r.circle_sigma[0].z(),
      r.circle_rounds,
      r.material.ks.x());
  EXPECT_NEAR(c.cx_px, scene.circle.cx_px, 0.01);
  EXPECT_NEAR(c.cy_px, scene.circle.cy_px, 0.01);
  EXPECT_NEAR(c.radius_px, scene.circle.radius_px, 0.01);
  EXPECT_NEAR(r.material.ks.x(), 0.4, 2e-3);
  EXPECT_NEAR(r.material.m, 0.2, 1e-3);
  // Held at the measured circle instead, the same fit is biased well past
  // its noise-only sigma: the estimate matters.
  Observation held = o;
  held.sphere_covariance.setZero();
  const FitResult biased = FitMaterial({held}, options);
  EXPECT_GT(std::abs(biased.material.ks.x() - 0.4), 5 * biased.sigma[kParamKs]);
}

}  // namespace
}  // namespace ctfit
