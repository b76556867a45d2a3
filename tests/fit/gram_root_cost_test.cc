// The solver's view of a block through GramRootCost: the same J^T J, J^T r
// and cost as the block's own rows, on a block with the highlight and on
// blocks where columns vanish (no specular, a held-like zero column).
#include "ctfit/fit/gram_root_cost.h"

#include <gtest/gtest.h>

#include <memory>

#include "../support/test_scenes.h"
#include "ctfit/fit/fast_pixel_block_residual.h"

namespace ctfit {
namespace {

using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct Rows {
  Eigen::VectorXd r;
  RowMajor j;
};

Rows Evaluate(const ceres::CostFunction& cost, const double* x) {
  const int m = cost.num_residuals(), n = cost.parameter_block_sizes()[0];
  Rows out{Eigen::VectorXd(m), RowMajor(m, n)};
  const double* blocks[] = {x};
  double* jacobians[] = {out.j.data()};
  EXPECT_TRUE(cost.Evaluate(blocks, out.r.data(), jacobians));
  return out;
}

// Each entry of the Gram matrix [J r]^T [J r] within 1e-12 of its row's and
// column's scale, and the residuals-alone cost within 1e-13 of the cost.
void ExpectSameNormalEquations(const ceres::CostFunction& inner, const double* x) {
  const GramRootCost root(&inner);
  ASSERT_EQ(root.num_residuals(), inner.parameter_block_sizes()[0] + 1);
  const Rows a = Evaluate(inner, x), b = Evaluate(root, x);
  auto gram = [](const Rows& rows) {
    RowMajor aug(rows.j.rows(), rows.j.cols() + 1);
    aug << rows.j, rows.r;
    return Eigen::MatrixXd(aug.transpose() * aug);
  };
  const Eigen::MatrixXd ga = gram(a), gb = gram(b);
  for (int u = 0; u < ga.rows(); ++u) {
    for (int v = 0; v < ga.cols(); ++v) {
      const double scale = std::sqrt(ga(u, u) * ga(v, v));
      EXPECT_NEAR(gb(u, v), ga(u, v), 1e-12 * std::max(scale, 1e-300)) << u << ", " << v;
    }
  }
  std::vector<double> alone(size_t(root.num_residuals()));
  const double* blocks[] = {x};
  ASSERT_TRUE(root.Evaluate(blocks, alone.data(), nullptr));
  double cost = 0.0;
  for (double v : alone) cost += v * v;
  EXPECT_NEAR(cost, a.r.squaredNorm(), 1e-13 * a.r.squaredNorm());
}

TEST(GramRootCost, GivesTheSolverTheBlocksNormalEquations) {
  const Material truth = testing::MakeMaterial(
      0.25, 1.6, 0.5, {0.4, 0.3, 0.2}, {0.01, 0.01, 0.01}, FresnelAngle::kIncidence);
  const PixelSamples samples = testing::SmallSphereSamples(truth, {0.4, 0.3, 1.0});
  ASSERT_GT(samples.size(), 600u);
  const Parameterization parameterization(0.93, true, true);
  // Off the truth (residuals that are not zero), at the highlight and away
  // from it.
  MaterialVector x = parameterization.FromMaterial(
      testing::MakeMaterial(
          0.3, 1.5, 0.4, {0.45, 0.25, 0.2}, {0.02, 0.0, 0.01}, FresnelAngle::kIncidence)
          .ToVector());
  for (size_t begin : {size_t(0), samples.size() / 2, samples.size() - 256}) {
    SCOPED_TRACE(begin);
    const FastPixelBlockResidual inner(
        {&samples, begin, begin + 256, FresnelAngle::kIncidence, parameterization});
    ExpectSameNormalEquations(inner, x.data());
  }
}

TEST(GramRootCost, KeepsTheNormalEquationsWhereColumnsVanish) {
  // A roughness so small that the lobe underflows on most pixels: the
  // specular columns are zero or nearly, the Gram matrix singular.
  const Material truth = testing::MakeMaterial(
      0.25, 1.6, 0.5, {0.4, 0.3, 0.2}, {0.01, 0.01, 0.01}, FresnelAngle::kIncidence);
  const PixelSamples samples = testing::SmallSphereSamples(truth, {0.4, 0.3, 1.0});
  const Parameterization parameterization(0.93, true, true);
  MaterialVector x = parameterization.FromMaterial(
      testing::MakeMaterial(
          0.01, 1.5, 0.4, {0.45, 0.25, 0.2}, {0.02, 0.0, 0.01}, FresnelAngle::kIncidence)
          .ToVector());
  const FastPixelBlockResidual inner(
      {&samples, 0, 256, FresnelAngle::kIncidence, parameterization});
  ExpectSameNormalEquations(inner, x.data());
}

}  // namespace
}  // namespace ctfit
