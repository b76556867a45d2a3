// cook-torrance-2 in the fitter: its autodiff Jacobian against a numeric one,
// the analytic-linear residual equal to the autodiff one, and render-then-fit
// round trips from the scan and from a deliberately wrong start.
#include <ceres/gradient_checker.h>
#include <gtest/gtest.h>

#include "../support/residual_checks.h"
#include "../support/test_scenes.h"
#include "ctfit/fit/fast_pixel_block_residual.h"
#include "ctfit/fit/fit_material.h"
#include "ctfit/fit/pixel_block_residual.h"

namespace ctfit {
namespace {

using TwoLobeResidual = PixelBlockResidualT<CookTorrance2Model>;
using FastTwoLobeResidual = FastPixelBlockResidualT<CookTorrance2Model>;
constexpr ModelKind kTwoLobes = ModelKind::kCookTorrance2;

Material TwoLobes(double m1,
                  double m2,
                  double eta,
                  double ks1,
                  double ks2,
                  const Eigen::Vector3d& kd,
                  const Eigen::Vector3d& ambient = Eigen::Vector3d::Zero()) {
  Material m = Material::Plastic(m1, eta, ks1, kd, ambient);
  m.model = kTwoLobes;
  m.m2 = m2;
  m.ks2 = ks2;
  return m;
}

MaterialVector Vector(const Material& m) { return m.ToVector(); }

TEST(TwoLobeResidual, AutodiffJacobianMatchesNumeric) {
  const Material truth = TwoLobes(0.12, 0.4, 1.6, 0.3, 0.2, {0.5, 0.3, 0.2}, {0.01, 0.01, 0.01});
  const PixelSamples samples = testing::SmallSphereSamples(truth, {0.4, 0.3, 1.0});
  ASSERT_GT(samples.size(), 300u);
  for (const bool reparameterize : {false, true}) {
    SCOPED_TRACE(reparameterize ? "r and amplitude variables" : "plain variables");
    const Parameterization param(0.93, reparameterize, reparameterize, false, kTwoLobes);
    ASSERT_EQ(param.NumVariables(), kNumMaterialParameters);
    std::unique_ptr<ceres::CostFunction> cost(
        TwoLobeResidual::Create({&samples, 100, 300, FresnelAngle::kIncidence, param}));
    ceres::NumericDiffOptions numeric;
    numeric.ridders_relative_initial_step_size = 1e-4;
    ceres::GradientChecker checker(
        cost.get(), static_cast<const std::vector<const ceres::Manifold*>*>(nullptr), numeric);
    ceres::GradientChecker::ProbeResults results;
    const MaterialVector at = Vector(TwoLobes(0.1, 0.35, 1.8, 0.25, 0.15, {0.4, 0.2, 0.1}));
    MaterialVector x = reparameterize ? param.FromMaterial(at) : at;
    const double* blocks[] = {x.data()};
    checker.Probe(blocks, 1e-7, &results);
    const ceres::Matrix& autodiff = results.jacobians[0];
    const ceres::Matrix& numeric_jacobian = results.numeric_jacobians[0];
    for (int col = 0; col < autodiff.cols(); ++col) {
      const double scale = numeric_jacobian.col(col).cwiseAbs().maxCoeff();
      for (int row = 0; row < autodiff.rows(); ++row) {
        EXPECT_NEAR(autodiff(row, col), numeric_jacobian(row, col), 1e-8 * scale + 1e-11)
            << "d r" << row << " / d " << MaterialParameterName(col, false, kTwoLobes);
      }
    }
    // Both lobes move the pixels: m2's and ks2's columns are not empty.
    EXPECT_GT(numeric_jacobian.col(kParamM2).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_GT(numeric_jacobian.col(kParamKs2).cwiseAbs().maxCoeff(), 0.0);
  }
}

TEST(TwoLobeResidual, FastEqualsAutodiff) {
  const Material truth = TwoLobes(0.1, 0.45, 1.5, 0.3, 0.1, {0.5, 0.3, 0.2});
  const PixelSamples s = testing::SmallSphereSamples(truth, {-0.3, 0.2, 1.0});
  for (const FresnelAngle angle : {FresnelAngle::kIncidence, FresnelAngle::kHalf}) {
    for (const bool reparameterize : {false, true}) {
      const Parameterization param(0.9, reparameterize, reparameterize, false, kTwoLobes);
      std::unique_ptr<ceres::CostFunction> reference(
          TwoLobeResidual::Create({&s, 0, s.size(), angle, param}));
      const FastTwoLobeResidual fast({&s, 0, s.size(), angle, param});
      MaterialVector x =
          param.FromMaterial(Vector(TwoLobes(0.15, 0.3, 1.7, 0.2, 0.25, {0.4, 0.2, 0.3})));
      testing::ExpectSameResidualsAndJacobians(*reference, fast, x.data());
    }
  }
}

FitOptions TwoLobeOptions() {
  FitOptions options;
  options.model = kTwoLobes;
  options.selection.footprint_samples = 1;
  options.light_sigma_deg = 0.0;
  return options;
}

std::vector<Observation> TwoLights(const Material& truth) {
  std::vector<Observation> obs;
  for (const Eigen::Vector3d& light :
       {Eigen::Vector3d(0.3, 0.4, 1.0), Eigen::Vector3d(-1.0, 0.2, 0.6)})
    obs.push_back(testing::RenderObservation(truth, testing::CentreSampledScene(light)));
  return obs;
}

// Noiseless round trips: a sharp core on a broad haze, recovered to 1e-4 from
// the scan (no input) and from a start far off (lobes swapped in width).
TEST(TwoLobeRoundTrip, RecoversCoreAndHazeFromAWrongStart) {
  const Material truths[] = {
      TwoLobes(0.08, 0.35, 1.5, 0.3, 0.15, {0.4, 0.3, 0.2}, {0.01, 0.02, 0.0}),
      TwoLobes(0.15, 0.6, 1.8, 0.2, 0.3, {0.2, 0.5, 0.3})};
  for (const Material& truth : truths) {
    const std::vector<Observation> obs = TwoLights(truth);
    for (const bool wrong_start : {false, true}) {
      FitOptions options = TwoLobeOptions();
      if (wrong_start) options.initial = TwoLobes(0.3, 0.9, 3.0, 0.05, 0.05, {0.1, 0.1, 0.1});
      const FitResult r = FitMaterial(obs, options);
      SCOPED_TRACE(std::string(wrong_start ? "wrong start" : "scan") + ", m1 " +
                   std::to_string(truth.m));
      EXPECT_TRUE(r.converged);
      EXPECT_EQ(r.material.model, kTwoLobes);
      EXPECT_EQ(r.status[kParamEta], ParameterStatus::kFitted);
      EXPECT_EQ(r.status[kParamM2], ParameterStatus::kFitted);
      EXPECT_NEAR(r.material.m, truth.m, 1e-4 * truth.m);
      EXPECT_NEAR(r.material.m2, truth.m2, 1e-4 * truth.m2);
      EXPECT_NEAR(r.material.eta, truth.eta, 1e-4 * truth.eta);
      EXPECT_NEAR(r.material.ks.x(), truth.ks.x(), 1e-4 * truth.ks.x());
      EXPECT_NEAR(r.material.ks2, truth.ks2, 1e-4 * truth.ks2);
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(r.material.kd[c], truth.kd[c], 1e-4 * truth.kd[c]);
      EXPECT_TRUE(r.covariance_ok);
      EXPECT_GT(r.sigma[kParamKs2], 0.0);
    }
  }
}

TEST(TwoLobeFit, RefusesAColoredHighlight) {
  const Material truth = TwoLobes(0.1, 0.4, 1.5, 0.3, 0.1, {0.4, 0.3, 0.2});
  FitOptions options = TwoLobeOptions();
  options.colored_specular = true;
  EXPECT_THROW(FitMaterial(TwoLights(truth), options), std::invalid_argument);
}

}  // namespace
}  // namespace ctfit
