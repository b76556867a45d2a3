// The gltf-pbr model in the fitter: its autodiff Jacobian against a numeric
// one, the analytic-linear residual equal to the autodiff one, and
// render-then-fit round trips from a deliberately wrong start.
#include <ceres/gradient_checker.h>
#include <gtest/gtest.h>

#include "../support/residual_checks.h"
#include "../support/test_scenes.h"
#include "ctfit/fit/fast_pixel_block_residual.h"
#include "ctfit/fit/fit_material.h"
#include "ctfit/fit/pixel_block_residual.h"

namespace ctfit {
namespace {

using GltfResidual = PixelBlockResidualT<GltfPbrModel>;
using FastGltfResidual = FastPixelBlockResidualT<GltfPbrModel>;

// A glTF dielectric in ctfit's slots: roughness, ior, light scale E, the
// diffuse weight E baseColor / pi.
Material Gltf(double roughness,
              double ior,
              double light_scale,
              const Eigen::Vector3d& base_color,
              const Eigen::Vector3d& ambient = Eigen::Vector3d::Zero()) {
  Material m =
      Material::Plastic(roughness, ior, light_scale, light_scale * base_color / M_PI, ambient);
  m.model = ModelKind::kGltfPbr;
  m.fresnel_angle = FresnelAngle::kHalf;
  return m;
}

TEST(GltfPbrResidual, AutodiffJacobianMatchesNumeric) {
  const Material truth = Gltf(0.4, 1.6, 2.0, {0.6, 0.4, 0.3}, {0.01, 0.01, 0.01});
  const PixelSamples samples = testing::SmallSphereSamples(truth, {0.4, 0.3, 1.0});
  ASSERT_GT(samples.size(), 300u);
  for (const bool reparameterize : {false, true}) {
    SCOPED_TRACE(reparameterize ? "r and amplitude variables" : "plain variables");
    const Parameterization param(0.93, reparameterize, reparameterize, false, ModelKind::kGltfPbr);
    std::unique_ptr<ceres::CostFunction> cost(
        GltfResidual::Create({&samples, 100, 300, FresnelAngle::kHalf, param}));
    ceres::NumericDiffOptions numeric;
    numeric.ridders_relative_initial_step_size = 1e-4;
    ceres::GradientChecker checker(
        cost.get(), static_cast<const std::vector<const ceres::Manifold*>*>(nullptr), numeric);
    ceres::GradientChecker::ProbeResults results;
    const MaterialVector at = {0.35, 1.8, 1.5, 0.2, 0.1, 0.05, 0.02, 0.0, 0.01, 1.5, 1.5};
    MaterialVector x = reparameterize ? param.FromMaterial(at) : at;
    const double* blocks[] = {x.data()};
    checker.Probe(blocks, 1e-7, &results);
    const ceres::Matrix& autodiff = results.jacobians[0];
    const ceres::Matrix& numeric_jacobian = results.numeric_jacobians[0];
    for (int col = 0; col < autodiff.cols(); ++col) {
      const double scale = numeric_jacobian.col(col).cwiseAbs().maxCoeff();
      for (int row = 0; row < autodiff.rows(); ++row) {
        EXPECT_NEAR(autodiff(row, col), numeric_jacobian(row, col), 1e-8 * scale + 1e-11)
            << "d r" << row << " / d " << MaterialParameterName(col, false, ModelKind::kGltfPbr);
      }
    }
    // ior moves the diffuse term too ((1 - F) baseColor / pi): its column is
    // not the specular term's alone.
    EXPECT_GT(numeric_jacobian.col(kParamEta).cwiseAbs().maxCoeff(), 0.0);
  }
}

TEST(GltfPbrResidual, FastEqualsAutodiff) {
  const Material truth = Gltf(0.3, 1.5, 3.0, {0.5, 0.3, 0.2});
  const PixelSamples s = testing::SmallSphereSamples(truth, {-0.3, 0.2, 1.0});
  for (const bool reparameterize : {false, true}) {
    const Parameterization param(0.9, reparameterize, reparameterize, false, ModelKind::kGltfPbr);
    std::unique_ptr<ceres::CostFunction> reference(
        GltfResidual::Create({&s, 0, s.size(), FresnelAngle::kHalf, param}));
    const FastGltfResidual fast({&s, 0, s.size(), FresnelAngle::kHalf, param});
    MaterialVector x =
        param.FromMaterial({0.25, 1.7, 2.0, 0.4, 0.2, 0.3, 0.02, 0.0, 0.01, 2.0, 2.0});
    testing::ExpectSameResidualsAndJacobians(*reference, fast, x.data());
  }
}

FitOptions GltfOptions() {
  FitOptions options;
  options.model = ModelKind::kGltfPbr;
  options.fresnel_angle = FresnelAngle::kHalf;
  options.selection.footprint_samples = 1;
  options.light_sigma_deg = 0.0;
  return options;
}

// Noiseless round trips: two lights (v.h differs between them, which is
// what lets the pixels tell ior apart; under one light F(v.h) is one
// number per image), from the grid scan and from a wrong start.
TEST(GltfPbrRoundTrip, RecoversRoughnessIorAndBaseColorFromAWrongStart) {
  const Material truths[] = {Gltf(0.45, 1.5, 3.0, {0.52, 0.31, 0.21}, {0.01, 0.02, 0.0}),
                             Gltf(0.2, 1.8, 1.5, {0.2, 0.6, 0.3}),
                             Gltf(0.7, 1.4, 5.0, {0.9, 0.8, 0.6})};
  for (const Material& truth : truths) {
    std::vector<Observation> obs;
    for (const Eigen::Vector3d& light :
         {Eigen::Vector3d(0.3, 0.4, 1.0), Eigen::Vector3d(-1.0, 0.2, 0.6)})
      obs.push_back(testing::RenderObservation(truth, testing::CentreSampledScene(light)));
    for (const bool wrong_start : {false, true}) {
      FitOptions options = GltfOptions();
      if (wrong_start) options.initial = Gltf(0.9, 3.0, 0.5, {0.1, 0.1, 0.1});
      const FitResult r = FitMaterial(obs, options);
      SCOPED_TRACE(std::string(wrong_start ? "wrong start" : "scan") + " roughness " +
                   std::to_string(truth.m));
      EXPECT_EQ(r.material.model, ModelKind::kGltfPbr);
      EXPECT_EQ(r.status[kParamEta], ParameterStatus::kFitted);
      EXPECT_NEAR(r.material.m, truth.m, 1e-4 * truth.m);
      EXPECT_NEAR(r.material.eta, truth.eta, 1e-4 * truth.eta);
      EXPECT_NEAR(r.material.ks.x(), truth.ks.x(), 1e-4 * truth.ks.x());
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(r.material.kd[c], truth.kd[c], 1e-4 * truth.kd[c]);
    }
  }
}

// One light: F(v.h) is one number for the whole image, so ior trades with
// the diffuse weight and the light scale; the fit holds it at its prior.
TEST(GltfPbrRoundTrip, OneLightLeavesIorAtItsPrior) {
  const Material truth = Gltf(0.45, 1.5, 3.0, {0.52, 0.31, 0.21});
  const Observation obs =
      testing::RenderObservation(truth, testing::CentreSampledScene({0.3, 0.4, 1.0}));
  const FitResult r = FitMaterial({obs}, GltfOptions());
  EXPECT_EQ(r.status[kParamEta], ParameterStatus::kPrior);
  EXPECT_NEAR(r.material.m, truth.m, 1e-4 * truth.m);
}

}  // namespace
}  // namespace ctfit
