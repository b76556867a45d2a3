// The autodiff Jacobian of the pixel-block residual against a numeric one
// (Ceres GradientChecker with Ridders' method).
#include "ctfit/fit/pixel_block_residual.h"

#include <ceres/gradient_checker.h>
#include <gtest/gtest.h>

#include "../support/residual_checks.h"
#include "../support/test_scenes.h"

namespace ctfit {
namespace {

void CheckJacobian(FresnelAngle angle, const MaterialVector& at) {
  const Material truth =
      testing::MakeMaterial(0.25, 1.6, 0.5, {0.4, 0.3, 0.2}, {0.01, 0.01, 0.01}, angle);
  const PixelSamples samples = testing::SmallSphereSamples(truth, {0.4, 0.3, 1.0});
  ASSERT_GT(samples.size(), 300u);
  for (const bool colored : {false, true}) {
    for (const bool reparameterize : {false, true}) {
      SCOPED_TRACE(std::string(reparameterize ? "r and amplitude variables" : "plain variables") +
                   (colored ? ", ks per channel" : ", scalar ks"));
      const Parameterization parameterization(0.93, reparameterize, reparameterize, colored);
      std::unique_ptr<ceres::CostFunction> cost(
          PixelBlockResidual::Create({&samples, 100, 300, angle, parameterization}));
      ceres::NumericDiffOptions numeric;
      numeric.ridders_relative_initial_step_size = 1e-4;
      ceres::GradientChecker checker(
          cost.get(), static_cast<const std::vector<const ceres::Manifold*>*>(nullptr), numeric);
      ceres::GradientChecker::ProbeResults results;
      MaterialVector p = reparameterize ? parameterization.FromMaterial(at) : at;
      const double* blocks[] = {p.data()};
      checker.Probe(blocks, 1e-7, &results);
      // Ceres' per-entry relative error flags entries of 1e-13 whose numeric
      // estimate is at round-off (far from the highlight the specular derivatives
      // underflow); compare each entry against its column's scale instead.
      const ceres::Matrix& autodiff = results.jacobians[0];
      const ceres::Matrix& numeric_jacobian = results.numeric_jacobians[0];
      ASSERT_EQ(autodiff.cols(), parameterization.NumVariables());
      for (int col = 0; col < autodiff.cols(); ++col) {
        const double scale = numeric_jacobian.col(col).cwiseAbs().maxCoeff();
        ASSERT_TRUE(std::isfinite(scale));
        for (int row = 0; row < autodiff.rows(); ++row) {
          EXPECT_NEAR(autodiff(row, col), numeric_jacobian(row, col), 1e-8 * scale + 1e-11)
              << "d r" << row << " / d " << MaterialParameterName(col);
        }
      }
      // Per-channel ks: each channel's residuals depend on its own ks slot only.
      for (int row = 0; colored && row < autodiff.rows(); ++row) {
        for (int c = 0; c < 3; ++c) {
          if (row % 3 != c) {
            EXPECT_EQ(autodiff(row, KsParameter(c)), 0.0)
                << "d r" << row << " / d ks, channel " << c;
          }
        }
      }
    }
  }
}

TEST(PixelBlockResidual, AutodiffJacobianMatchesNumericForIncidenceFresnel) {
  CheckJacobian(FresnelAngle::kIncidence,
                {0.3, 1.8, 0.4, 0.5, 0.2, 0.3, 0.02, 0.0, 0.01, 0.4, 0.4});
  CheckJacobian(FresnelAngle::kIncidence, {0.08, 4.0, 0.1, 0.9, 0.9, 0.1, 0.1, 0.2, 0.3, 0.1, 0.1});
  CheckJacobian(FresnelAngle::kIncidence,
                {0.2, 2.5, 0.9, 0.05, 0.04, 0.03, 0.01, 0.0, 0.02, 0.6, 0.3});  // a metal
}

TEST(PixelBlockResidual, AutodiffJacobianMatchesNumericForHalfFresnel) {
  CheckJacobian(FresnelAngle::kHalf, {0.3, 1.8, 0.4, 0.5, 0.2, 0.3, 0.02, 0.0, 0.01, 0.4, 0.4});
}

TEST(PixelBlockResidual, IsZeroAtTheTruth) {
  const Material truth = testing::MakeMaterial(0.25, 1.6, 0.5, {0.4, 0.3, 0.2});
  const PixelSamples samples = testing::SmallSphereSamples(truth, {-0.5, 0.2, 1.0});
  std::unique_ptr<ceres::CostFunction> cost(
      PixelBlockResidual::Create({&samples,
                                  0,
                                  samples.size(),
                                  FresnelAngle::kIncidence,
                                  Parameterization(1.0, false, false)}));
  MaterialVector p = truth.ToVector();
  const double* blocks[] = {p.data()};
  std::vector<double> r(3 * samples.size());
  ASSERT_TRUE(cost->Evaluate(blocks, r.data(), nullptr));
  for (double x : r) EXPECT_NEAR(x, 0.0, 1e-6);  // float32 image storage
}

}  // namespace
}  // namespace ctfit

namespace ctfit {
namespace {

// The light block (--fit-light) and the robust losses: the same Ridders
// check, on both parameter blocks, with the light off the sampled one.
TEST(PixelBlockResidual, AutodiffJacobianMatchesNumericWithTheLightAndARobustLoss) {
  const Material truth = testing::MakeMaterial(0.25, 1.6, 0.5, {0.4, 0.3, 0.2});
  const PixelSamples samples = testing::SmallSphereSamples(truth, {0.4, 0.3, 1.0});
  for (const LossKind kind : {LossKind::kNone, LossKind::kHuber, LossKind::kCauchy}) {
    SCOPED_TRACE(LossKindName(kind));
    const Parameterization parameterization(0.93, true, true);
    std::unique_ptr<ceres::CostFunction> cost(PixelBlockResidual::Create(
        {&samples, 100, 300, FresnelAngle::kIncidence, parameterization, RobustLoss{kind, 0.01}},
        true));
    ceres::NumericDiffOptions numeric;
    numeric.ridders_relative_initial_step_size = 1e-4;
    ceres::GradientChecker checker(
        cost.get(), static_cast<const std::vector<const ceres::Manifold*>*>(nullptr), numeric);
    ceres::GradientChecker::ProbeResults results;
    // A material and light away from the truth, so residuals are large
    // enough for the robust losses' outer branches.
    MaterialVector p =
        parameterization.FromMaterial({0.3, 1.8, 0.4, 0.5, 0.2, 0.3, 0.02, 0.0, 0.01, 0.4, 0.4});
    Eigen::Vector3d light = Eigen::Vector3d(0.45, 0.25, 1.0).normalized();
    const double* blocks[] = {p.data(), light.data()};
    checker.Probe(blocks, 1e-7, &results);
    ASSERT_EQ(results.jacobians.size(), 2u);
    for (int block = 0; block < 2; ++block) {
      const ceres::Matrix& autodiff = results.jacobians[block];
      const ceres::Matrix& numeric_jacobian = results.numeric_jacobians[block];
      for (int col = 0; col < autodiff.cols(); ++col) {
        const double scale = numeric_jacobian.col(col).cwiseAbs().maxCoeff();
        ASSERT_TRUE(std::isfinite(scale));
        for (int row = 0; row < autodiff.rows(); ++row) {
          // Huber's second derivative jumps at |r| = a, and Ridders'
          // extrapolation across the kink is good to about 1e-4 only.
          const double tolerance = kind == LossKind::kHuber ? 1e-4 : 1e-7;
          EXPECT_NEAR(autodiff(row, col), numeric_jacobian(row, col), tolerance * scale + 1e-11)
              << "block " << block << " d r" << row << " / d x" << col;
        }
      }
    }
  }
}

// With the light block at the sampled light, the residuals equal those of
// the precomputed-cosine path: the two evaluate one model.
TEST(PixelBlockResidual, LightBlockAgreesWithPrecomputedCosines) {
  const Material truth = testing::MakeMaterial(0.15, 1.6, 0.5, {0.4, 0.3, 0.2});
  const Eigen::Vector3d light(-0.5, 0.2, 1.0);
  const PixelSamples samples = testing::SmallSphereSamples(truth, light);
  const Parameterization parameterization(samples.v_dot_h, true, true);
  std::unique_ptr<ceres::CostFunction> given(PixelBlockResidual::Create(
      {&samples, 0, samples.size(), FresnelAngle::kIncidence, parameterization}));
  std::unique_ptr<ceres::CostFunction> fitted(PixelBlockResidual::Create(
      {&samples, 0, samples.size(), FresnelAngle::kIncidence, parameterization, {}}, true));
  MaterialVector p =
      parameterization.FromMaterial({0.2, 1.5, 0.4, 0.5, 0.2, 0.3, 0.02, 0.0, 0.01, 0.4, 0.4});
  Eigen::Vector3d l = light.normalized();
  const double* one[] = {p.data()};
  const double* two[] = {p.data(), l.data()};
  std::vector<double> a(3 * samples.size()), b(3 * samples.size());
  ASSERT_TRUE(given->Evaluate(one, a.data(), nullptr));
  ASSERT_TRUE(fitted->Evaluate(two, b.data(), nullptr));
  for (size_t i = 0; i < a.size(); ++i) EXPECT_NEAR(a[i], b[i], 1e-12) << i;
}

}  // namespace
}  // namespace ctfit

#include "ctfit/fit/fast_pixel_block_residual.h"
#include "ctfit/material/conventions.h"

namespace ctfit {
namespace {

// The analytic-linear residual against the autodiff one: values and every
// Jacobian entry, with footprints, censored pixels, both Fresnel variants,
// held parameters' mappings and the robust losses.
TEST(FastPixelBlockResidual, EqualsTheAutodiffResidualAndJacobian) {
  const Material truth = testing::MakeMaterial(0.12, 1.6, 0.5, {0.4, 0.3, 0.2});
  RenderOptions o;
  o.width = o.height = 48;
  o.circle = {24, 24, 20};
  o.light = {0.4, 0.3, 1.0};
  Observation obs = testing::RenderObservation(truth, o);
  auto clipped = std::make_shared<Image>(*obs.image);
  for (size_t i = 0; i < clipped->saturated.size(); ++i)
    clipped->saturated[i] = clipped->rgb[3 * i] > 0.6f;
  obs.image = clipped;
  PixelSamples s = SelectPixels(obs, 0, {});
  ASSERT_GT(AddPixelFootprints(obs, truth, {}, &s), 10u);
  ASSERT_GT(std::count(s.censored.begin(), s.censored.end(), uint8_t(1)), 3);
  for (const FresnelAngle angle : {FresnelAngle::kIncidence, FresnelAngle::kHalf}) {
    for (const bool reparameterize : {false, true}) {
      for (const LossKind kind : {LossKind::kNone, LossKind::kHuber, LossKind::kCauchy}) {
        for (const bool colored : {false, true}) {
          const Parameterization param(0.93, reparameterize, reparameterize, colored);
          const RobustLoss loss{kind, 0.02};
          std::unique_ptr<ceres::CostFunction> reference(
              PixelBlockResidual::Create({&s, 0, s.size(), angle, param, loss}));
          const FastPixelBlockResidual fast({&s, 0, s.size(), angle, param, loss});
          ASSERT_EQ(fast.num_residuals(), reference->num_residuals());
          MaterialVector x = param.FromMaterial({0.15,
                                                 1.8,
                                                 0.4,
                                                 0.5,
                                                 0.2,
                                                 0.3,
                                                 0.02,
                                                 0.0,
                                                 0.01,
                                                 colored ? 0.3 : 0.4,
                                                 colored ? 0.2 : 0.4});
          ASSERT_EQ(fast.parameter_block_sizes()[0], param.NumVariables());
          testing::ExpectSameResidualsAndJacobians(
              *reference,
              fast,
              x.data(),
              std::string(" ") + FresnelAngleName(angle) + " " + LossKindName(kind) +
                  " reparameterized " + std::to_string(reparameterize) + " colored " +
                  std::to_string(colored));
        }
      }
    }
  }
}

}  // namespace
}  // namespace ctfit
