#include "ctfit/fit/covariance.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <thread>

namespace ctfit {

namespace {

using MaterialColumn = Eigen::Matrix<double, kNumMaterialParameters, 1>;
using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// J^T J and J^T r over every residual block, in the ambient coordinates of
// the blocks [variables (9), lights[0] (3), lights[1] (3), ...], on `threads`
// threads. A residual block touches the material and at most one light, so
// each block's small product is scattered into the big one.
void NormalEquations(ceres::Problem& problem,
                     const double* variables,
                     const std::vector<double*>& lights,
                     int threads,
                     Eigen::MatrixXd* jtj,
                     Eigen::VectorXd* jtr) {
  const int dims = kNumMaterialParameters + 3 * int(lights.size());
  auto offset_of = [&](const double* block) {
    if (block == variables) return 0;
    for (size_t k = 0; k < lights.size(); ++k) {
      if (lights[k] == block) return kNumMaterialParameters + 3 * int(k);
    }
    throw std::logic_error("covariance: a parameter block that is neither the material nor a light");
  };
  std::vector<ceres::ResidualBlockId> blocks;
  problem.GetResidualBlocks(&blocks);
  threads = std::max(1, std::min<int>(threads, int(blocks.size())));
  std::vector<Eigen::MatrixXd> partial(threads, Eigen::MatrixXd::Zero(dims, dims));
  std::vector<Eigen::VectorXd> partial_r(threads, Eigen::VectorXd::Zero(dims));
  auto accumulate = [&](int t) {
    std::vector<double> residuals;
    std::vector<std::vector<double>> jacobian;
    std::vector<double*> parameter_blocks;
    for (size_t b = t; b < blocks.size(); b += threads) {
      problem.GetParameterBlocksForResidualBlock(blocks[b], &parameter_blocks);
      const ceres::CostFunction* cost = problem.GetCostFunctionForResidualBlock(blocks[b]);
      const int rows = cost->num_residuals();
      const std::vector<int32_t>& sizes = cost->parameter_block_sizes();
      residuals.resize(rows);
      jacobian.resize(sizes.size());
      std::vector<double*> jacobians(sizes.size());
      int columns = 0;
      for (size_t p = 0; p < sizes.size(); ++p) {
        jacobian[p].resize(size_t(rows) * sizes[p]);
        jacobians[p] = jacobian[p].data();
        columns += sizes[p];
      }
      std::vector<const double*> parameters(parameter_blocks.begin(), parameter_blocks.end());
      if (!cost->Evaluate(parameters.data(), residuals.data(), jacobians.data())) continue;
      RowMajor j(rows, columns);
      std::vector<int> place;  // local column -> ambient column
      for (size_t p = 0, col = 0; p < sizes.size(); ++p) {
        j.middleCols(col, sizes[p]) = Eigen::Map<const RowMajor>(jacobian[p].data(), rows, sizes[p]);
        const int offset = offset_of(parameter_blocks[p]);
        for (int c = 0; c < sizes[p]; ++c) place.push_back(offset + c);
        col += sizes[p];
      }
      const Eigen::MatrixXd local = j.transpose() * j;
      const Eigen::VectorXd local_r = j.transpose() * Eigen::Map<const Eigen::VectorXd>(residuals.data(), rows);
      for (int a = 0; a < columns; ++a) {
        partial_r[t](place[a]) += local_r(a);
        for (int c = 0; c < columns; ++c) partial[t](place[a], place[c]) += local(a, c);
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(accumulate, t);
  accumulate(0);
  for (auto& th : pool) th.join();
  *jtj = Eigen::MatrixXd::Zero(dims, dims);
  *jtr = Eigen::VectorXd::Zero(dims);
  for (int t = 0; t < threads; ++t) {
    *jtj += partial[t];
    *jtr += partial_r[t];
  }
}

// The lights the problem holds besides `variables`.
std::vector<double*> OtherBlocks(ceres::Problem& problem, const double* variables) {
  std::vector<double*> all, others;
  problem.GetParameterBlocks(&all);
  for (double* b : all) {
    if (b != variables) others.push_back(b);
  }
  return others;
}

}  // namespace

MaterialColumn CostGradient(ceres::Problem& problem, const double* variables, int threads, MaterialColumn* curvature) {
  Eigen::MatrixXd jtj;
  Eigen::VectorXd jtr;
  NormalEquations(problem, variables, OtherBlocks(problem, variables), threads, &jtj, &jtr);
  if (curvature) *curvature = jtj.diagonal().head<kNumMaterialParameters>();
  return jtr.head<kNumMaterialParameters>();
}

VariableCovariance ComputeVariableCovariance(ceres::Problem& problem,
                                             const double* variables,
                                             const std::vector<int>& fixed,
                                             int threads,
                                             const std::vector<double*>& lights) {
  Eigen::MatrixXd jtj;
  Eigen::VectorXd jtr;
  NormalEquations(problem, variables, lights, threads, &jtj, &jtr);

  // Into tangent coordinates: the identity for the material (held entries
  // are dropped below), each light's PlusJacobian (3 x 2) at its value.
  const int ambient = int(jtj.rows());
  const int tangent = kNumMaterialParameters + 2 * int(lights.size());
  Eigen::MatrixXd p = Eigen::MatrixXd::Zero(ambient, tangent);
  p.topLeftCorner<kNumMaterialParameters, kNumMaterialParameters>().setIdentity();
  for (size_t k = 0; k < lights.size(); ++k) {
    const ceres::Manifold* manifold = problem.GetManifold(lights[k]);
    Eigen::Matrix<double, 3, 2, Eigen::RowMajor> plus;
    if (manifold == nullptr || manifold->AmbientSize() != 3 || manifold->TangentSize() != 2 ||
        !manifold->PlusJacobian(lights[k], plus.data())) {
      throw std::logic_error("covariance: a light block without a sphere manifold");
    }
    p.block<3, 2>(kNumMaterialParameters + 3 * int(k), kNumMaterialParameters + 2 * int(k)) = plus;
  }
  const Eigen::MatrixXd h = p.transpose() * jtj * p;

  std::vector<int> free;
  std::vector<double> magnitude;  // a typical size of each free variable
  for (int i = 0; i < kNumMaterialParameters; ++i) {
    if (std::find(fixed.begin(), fixed.end(), i) == fixed.end()) {
      free.push_back(i);
      magnitude.push_back(std::max(std::abs(variables[i]), 1e-3));
    }
  }
  for (int i = kNumMaterialParameters; i < tangent; ++i) {
    free.push_back(i);
    magnitude.push_back(1.0);  // radians
  }
  VariableCovariance out;
  const int n = int(free.size());
  if (n == 0) return out;
  Eigen::MatrixXd a(n, n);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) a(r, c) = h(free[r], free[c]);
  // Jacobi scaling first, so the condition number speaks of the parameters'
  // information, not of their units.
  Eigen::VectorXd scale = a.diagonal().cwiseMax(0.0).cwiseSqrt();
  // A variable whose relative change moves the pixels by round-off only (e.g.
  // eta where F is one constant) is undetermined; Jacobi scaling would blow
  // its round-off derivative up to look like information.
  Eigen::VectorXd sensitivity(n);
  for (int r = 0; r < n; ++r) sensitivity(r) = scale(r) * magnitude[r];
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
  Eigen::MatrixXd full = Eigen::MatrixXd::Zero(tangent, tangent);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) full(free[r], free[c]) = inverse(r, c);
  out.covariance = full.topLeftCorner<kNumMaterialParameters, kNumMaterialParameters>();
  for (size_t k = 0; k < lights.size(); ++k) {
    const int o = kNumMaterialParameters + 2 * int(k);
    out.light_covariance.push_back(full.block<2, 2>(o, o));
  }
  out.ok = true;
  return out;
}

}  // namespace ctfit
