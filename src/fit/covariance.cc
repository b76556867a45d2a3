#include "ctfit/fit/covariance.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <thread>

namespace ctfit {

namespace {

using MaterialColumn = Eigen::Matrix<double, kNumMaterialParameters, 1>;

// J^T J and J^T r over every residual block, on `threads` threads.
void NormalEquations(ceres::Problem& problem, const double* variables, int threads, MaterialMatrix* jtj,
                     MaterialColumn* jtr) {
  std::vector<ceres::ResidualBlockId> blocks;
  problem.GetResidualBlocks(&blocks);
  threads = std::max(1, std::min<int>(threads, int(blocks.size())));
  std::vector<MaterialMatrix> partial(threads, MaterialMatrix::Zero());
  std::vector<MaterialColumn> partial_r(threads, MaterialColumn::Zero());
  auto accumulate = [&](int t) {
    std::vector<double> residuals, jacobian;
    const double* parameters[] = {variables};
    for (size_t b = t; b < blocks.size(); b += threads) {
      const ceres::CostFunction* cost = problem.GetCostFunctionForResidualBlock(blocks[b]);
      const int rows = cost->num_residuals();
      residuals.resize(rows);
      jacobian.resize(size_t(rows) * kNumMaterialParameters);
      double* jacobians[] = {jacobian.data()};
      if (!cost->Evaluate(parameters, residuals.data(), jacobians)) continue;
      const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, kNumMaterialParameters, Eigen::RowMajor>> j(
          jacobian.data(), rows, kNumMaterialParameters);
      partial[t].noalias() += j.transpose() * j;
      partial_r[t].noalias() += j.transpose() * Eigen::Map<const Eigen::VectorXd>(residuals.data(), rows);
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(accumulate, t);
  accumulate(0);
  for (auto& th : pool) th.join();
  jtj->setZero();
  jtr->setZero();
  for (int t = 0; t < threads; ++t) {
    *jtj += partial[t];
    *jtr += partial_r[t];
  }
}

}  // namespace

MaterialColumn CostGradient(ceres::Problem& problem, const double* variables, int threads) {
  MaterialMatrix jtj;
  MaterialColumn jtr;
  NormalEquations(problem, variables, threads, &jtj, &jtr);
  return jtr;
}

VariableCovariance ComputeVariableCovariance(ceres::Problem& problem,
                                             const double* variables,
                                             const std::vector<int>& fixed,
                                             int threads) {
  MaterialMatrix jtj;
  MaterialColumn jtr;
  NormalEquations(problem, variables, threads, &jtj, &jtr);

  std::vector<int> free;
  for (int i = 0; i < kNumMaterialParameters; ++i) {
    if (std::find(fixed.begin(), fixed.end(), i) == fixed.end()) free.push_back(i);
  }
  VariableCovariance out;
  const int n = int(free.size());
  if (n == 0) return out;
  Eigen::MatrixXd a(n, n);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) a(r, c) = jtj(free[r], free[c]);
  // Jacobi scaling first, so the condition number speaks of the parameters'
  // information, not of their units.
  Eigen::VectorXd scale = a.diagonal().cwiseMax(0.0).cwiseSqrt();
  // A variable whose relative change moves the pixels by round-off only (e.g.
  // eta where F is one constant) is undetermined; Jacobi scaling would blow
  // its round-off derivative up to look like information.
  Eigen::VectorXd sensitivity(n);
  for (int r = 0; r < n; ++r) sensitivity(r) = scale(r) * std::max(std::abs(variables[free[r]]), 1e-3);
  constexpr double kMinRelativeSensitivity = 1e-8;
  if ((sensitivity.array() <= kMinRelativeSensitivity * sensitivity.maxCoeff()).any()) return out;
  scale = scale.cwiseInverse();
  const Eigen::MatrixXd b = scale.asDiagonal() * a * scale.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(b);
  const double lo = eig.eigenvalues().minCoeff(), hi = eig.eigenvalues().maxCoeff();
  out.reciprocal_condition = hi > 0 ? lo / hi : 0.0;
  constexpr double kMinReciprocalCondition = 1e-14;
  if (!(out.reciprocal_condition > kMinReciprocalCondition)) return out;
  const Eigen::MatrixXd inverse = scale.asDiagonal() *
                                  (eig.eigenvectors() * eig.eigenvalues().cwiseInverse().asDiagonal() *
                                   eig.eigenvectors().transpose()) *
                                  scale.asDiagonal();
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) out.covariance(free[r], free[c]) = inverse(r, c);
  out.ok = true;
  return out;
}

}  // namespace ctfit
