// The per-pixel robust residual transform against Ceres' own loss
// functions, and its effect on a fit with speckle.
#include "ctfit/fit/robust_loss.h"

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <random>

#include "../support/test_scenes.h"
#include "ctfit/fit/fit_material.h"

namespace ctfit {
namespace {

// sum r'^2 = sum rho(r^2) with rho as ceres::HuberLoss / CauchyLoss define it.
TEST(RobustLoss, SquaredTransformIsCeresRho) {
  const double a = 0.05;
  const ceres::HuberLoss huber(a);
  const ceres::CauchyLoss cauchy(a);
  for (double r : {-3.0, -0.2, -0.05, -0.01, -1e-6, 0.0, 1e-9, 0.03, 0.05, 0.051, 0.4, 10.0}) {
    double rho[3];
    huber.Evaluate(r * r, rho);
    const double h = RobustLoss{LossKind::kHuber, a}.Apply(r);
    EXPECT_NEAR(h * h, rho[0], 1e-12 * std::max(1.0, rho[0])) << "huber r = " << r;
    cauchy.Evaluate(r * r, rho);
    const double c = RobustLoss{LossKind::kCauchy, a}.Apply(r);
    EXPECT_NEAR(c * c, rho[0], 1e-12 * std::max(1.0, rho[0])) << "cauchy r = " << r;
    // The sign is kept, so the Jacobian points the right way.
    EXPECT_GE(h * r, 0.0);
    EXPECT_GE(c * r, 0.0);
    EXPECT_EQ(RobustLoss{}.Apply(r), r);
  }
}

TEST(RobustLoss, IsTheIdentityNearZeroAndBoundedFarOut) {
  for (const LossKind kind : {LossKind::kHuber, LossKind::kCauchy}) {
    const RobustLoss loss{kind, 0.02};
    EXPECT_NEAR(loss.Apply(1e-4), 1e-4, 1e-8) << LossKindName(kind);
    // A residual 100x the scale weighs far less than its square.
    EXPECT_LT(loss.Apply(2.0) * loss.Apply(2.0), 0.05 * 4.0) << LossKindName(kind);
  }
  EXPECT_THROW((RobustLoss{LossKind::kHuber, 0.0}.Check()), std::invalid_argument);
  EXPECT_THROW((RobustLoss{LossKind::kCauchy, std::nan("")}.Check()), std::invalid_argument);
  EXPECT_THROW(ParseLossKind("tukey"), std::invalid_argument);
}

// Dust and speckle: 3% of the pixels set to bright or dark junk. Least
// squares is pulled off; Huber and Cauchy recover the material.
TEST(RobustLoss, FitThroughSpeckleRecoversTheMaterial) {
  const Material truth = testing::MakeMaterial(0.2, 1.6, 0.5, {0.5, 0.3, 0.2});
  RenderOptions o;
  o.width = o.height = 160;
  o.circle = {80.3, 79.8, 64};
  o.light = {0.3, 0.4, 1.0};
  o.noise_sigma = 0.003;
  Observation obs = testing::RenderObservation(truth, o);
  auto image = std::make_shared<Image>(*obs.image);
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> pick(0, image->width * image->height - 1);
  std::bernoulli_distribution bright(0.5);
  for (int k = 0; k < image->width * image->height * 3 / 100; ++k) {
    float* p = &image->rgb[3 * size_t(pick(rng))];
    const float v = bright(rng) ? 0.9f : 0.0f;
    p[0] = p[1] = p[2] = v;
  }
  obs.image = image;
  auto error = [&](const Material& got) {
    return std::max({std::abs(got.m / truth.m - 1),
                     std::abs(got.ks.x() / truth.ks.x() - 1),
                     (got.kd - truth.kd).cwiseAbs().maxCoeff() / truth.kd.maxCoeff()});
  };
  FitOptions plain;
  plain.fixed[kParamEta] = truth.eta;
  const FitResult least_squares = FitMaterial({obs}, plain);
  for (const LossKind kind : {LossKind::kHuber, LossKind::kCauchy}) {
    FitOptions robust = plain;
    robust.loss = {kind, 0.01};
    const FitResult r = FitMaterial({obs}, robust);
    EXPECT_LT(error(r.material), 0.02) << LossKindName(kind);
    EXPECT_LT(error(r.material), 0.5 * error(least_squares.material)) << LossKindName(kind);
  }
}

}  // namespace
}  // namespace ctfit
