#pragma once
// A check the residual tests share: two cost functions (the autodiff
// reference and the analytic-linear fast residual) give the same residuals
// (1e-12) and Jacobians (1e-10 relative) at the variables x; and the fast
// residual's residuals alone (its pass without dual numbers) equal those it
// gives with its Jacobian (1e-12).
#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace ctfit::testing {

inline void ExpectSameResidualsAndJacobians(const ceres::CostFunction& reference,
                                            const ceres::CostFunction& fast,
                                            const double* x,
                                            const std::string& label = "") {
  const double* blocks[] = {x};
  const size_t n = size_t(fast.num_residuals());
  const size_t columns = size_t(fast.parameter_block_sizes()[0]);
  ASSERT_EQ(reference.parameter_block_sizes()[0], int(columns)) << label;
  std::vector<double> ra(n), rb(n), ja(n * columns), jb(n * columns);
  double* jacobians_a[] = {ja.data()};
  double* jacobians_b[] = {jb.data()};
  ASSERT_TRUE(reference.Evaluate(blocks, ra.data(), jacobians_a)) << label;
  ASSERT_TRUE(fast.Evaluate(blocks, rb.data(), jacobians_b)) << label;
  for (size_t i = 0; i < n; ++i) ASSERT_NEAR(ra[i], rb[i], 1e-12) << "residual " << i << label;
  std::vector<double> alone(n);
  ASSERT_TRUE(fast.Evaluate(blocks, alone.data(), nullptr)) << label;
  for (size_t i = 0; i < n; ++i)
    ASSERT_NEAR(alone[i], rb[i], 1e-12) << "residual without Jacobian " << i << label;
  for (size_t i = 0; i < ja.size(); ++i) {
    ASSERT_NEAR(ja[i], jb[i], 1e-10 * std::max(1.0, std::abs(ja[i])))
        << "row " << i / columns << ", column " << i % columns << label;
  }
}

}  // namespace ctfit::testing
