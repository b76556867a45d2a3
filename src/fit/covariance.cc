#include "ctfit/fit/covariance.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <thread>

namespace ctfit {

namespace {

using MaterialColumn = Eigen::Matrix<double, kNumMaterialParameters, 1>;
using RowMajor = RowMajorMatrix;

// J^T J and J^T r over every residual block, in the ambient coordinates of
// the blocks [variables (9), lights[0] (3), lights[1] (3), ...], on `threads`
// threads; with `geometry`, also J^T G. A residual block touches the material
// and at most one light, so each block's small product is scattered into the
// big one.
void NormalEquations(ceres::Problem& problem,
                     const double* variables,
                     const std::vector<double*>& lights,
                     int threads,
                     Eigen::MatrixXd* jtj,
                     Eigen::VectorXd* jtr,
                     const GeometryJacobian* geometry = nullptr,
                     Eigen::MatrixXd* jtg = nullptr,
                     Eigen::VectorXd* gtr = nullptr) {
  const int dims = kNumMaterialParameters + 3 * int(lights.size());
  auto offset_of = [&](const double* block) {
    if (block == variables) return 0;
    for (size_t k = 0; k < lights.size(); ++k) {
      if (lights[k] == block) return kNumMaterialParameters + 3 * int(k);
    }
    throw std::logic_error(
        "covariance: a parameter block that is neither the material nor a light");
  };
  std::vector<ceres::ResidualBlockId> blocks;
  problem.GetResidualBlocks(&blocks);
  // Each block's observation and first row within it: blocks are added
  // observation by observation, in order (material_problem.h).
  const int q = geometry ? geometry->size() : 0;
  std::vector<std::pair<int, int>> block_rows(blocks.size(), {0, 0});
  if (geometry) {
    size_t k = 0;
    int row = 0;
    for (size_t b = 0; b < blocks.size(); ++b) {
      while (k < geometry->per_observation.size() &&
             row >= int(geometry->per_observation[k].rows())) {
        ++k;
        row = 0;
      }
      if (k == geometry->per_observation.size())
        throw std::logic_error("covariance: geometry rows do not match");
      block_rows[b] = {int(k), row};
      row += problem.GetCostFunctionForResidualBlock(blocks[b])->num_residuals();
    }
  }
  threads = std::max(1, std::min<int>(threads, int(blocks.size())));
  std::vector<Eigen::MatrixXd> partial(threads, Eigen::MatrixXd::Zero(dims, dims));
  std::vector<Eigen::VectorXd> partial_r(threads, Eigen::VectorXd::Zero(dims));
  std::vector<Eigen::MatrixXd> partial_g(threads, Eigen::MatrixXd::Zero(dims, q));
  std::vector<Eigen::VectorXd> partial_gr(threads, Eigen::VectorXd::Zero(q));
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
        j.middleCols(col, sizes[p]) =
            Eigen::Map<const RowMajor>(jacobian[p].data(), rows, sizes[p]);
        const int offset = offset_of(parameter_blocks[p]);
        for (int c = 0; c < sizes[p]; ++c) place.push_back(offset + c);
        col += sizes[p];
      }
      const Eigen::MatrixXd local = j.transpose() * j;
      const Eigen::VectorXd local_r =
          j.transpose() * Eigen::Map<const Eigen::VectorXd>(residuals.data(), rows);
      for (int a = 0; a < columns; ++a) {
        partial_r[t](place[a]) += local_r(a);
        for (int c = 0; c < columns; ++c) partial[t](place[a], place[c]) += local(a, c);
      }
      if (geometry) {
        const auto [k, row] = block_rows[b];
        const RowMajor& g = geometry->per_observation[size_t(k)];
        const Eigen::MatrixXd local_g = j.transpose() * g.middleRows(row, rows);
        const std::vector<int>& to = geometry->columns[size_t(k)];
        for (int a = 0; a < columns; ++a)
          for (int c = 0; c < int(to.size()); ++c)
            partial_g[t](place[a], to[size_t(c)]) += local_g(a, c);
        const Eigen::VectorXd local_gr = g.middleRows(row, rows).transpose() *
                                         Eigen::Map<const Eigen::VectorXd>(residuals.data(), rows);
        for (int c = 0; c < int(to.size()); ++c) partial_gr[t](to[size_t(c)]) += local_gr(c);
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
  if (jtg) {
    *jtg = Eigen::MatrixXd::Zero(dims, q);
    for (int t = 0; t < threads; ++t) *jtg += partial_g[t];
  }
  if (gtr) {
    *gtr = Eigen::VectorXd::Zero(q);
    for (int t = 0; t < threads; ++t) *gtr += partial_gr[t];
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

MaterialColumn CostGradient(ceres::Problem& problem,
                            const double* variables,
                            int threads,
                            MaterialColumn* curvature) {
  Eigen::MatrixXd jtj;
  Eigen::VectorXd jtr;
  NormalEquations(problem, variables, OtherBlocks(problem, variables), threads, &jtj, &jtr);
  if (curvature) *curvature = jtj.diagonal().head<kNumMaterialParameters>();
  return jtr.head<kNumMaterialParameters>();
}

VariableCovariance ComputeVariableCovariance(
    ceres::Problem& problem,
    const double* variables,
    const std::vector<int>& fixed,
    int threads,
    const std::vector<double*>& lights,
    const GeometryJacobian* geometry,
    const std::vector<std::pair<int, double>>& held_priors) {
  Eigen::MatrixXd jtj, jtg;
  Eigen::VectorXd jtr, gtr;
  NormalEquations(problem, variables, lights, threads, &jtj, &jtr, geometry, &jtg, &gtr);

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
  const Eigen::MatrixXd inverse =
      scale.asDiagonal() *
      (eig.eigenvectors() * eig.eigenvalues().cwiseInverse().asDiagonal() *
       eig.eigenvectors().transpose()) *
      scale.asDiagonal();
  auto to_tangent = [&](const Eigen::MatrixXd& m) {
    Eigen::MatrixXd full = Eigen::MatrixXd::Zero(tangent, tangent);
    for (int r = 0; r < n; ++r)
      for (int c = 0; c < n; ++c) full(free[r], free[c]) = m(r, c);
    return full;
  };
  out.noise_only =
      to_tangent(inverse).topLeftCorner<kNumMaterialParameters, kNumMaterialParameters>();
  Eigen::MatrixXd joint = inverse;  // the variables' block of the joint inverse
  Eigen::MatrixXd added = Eigen::MatrixXd::Zero(n, n);
  const int q = geometry ? geometry->size() : 0, e = geometry ? geometry->estimated : 0, l = q - e;
  const int hp = int(held_priors.size());
  if (q > 0 || hp > 0) {
    const Eigen::MatrixXd tangent_g =
        q > 0 ? Eigen::MatrixXd(p.transpose() * jtg) : Eigen::MatrixXd::Zero(tangent, 0);
    const Eigen::VectorXd tangent_r = p.transpose() * jtr;
    Eigen::MatrixXd bg(n, q);
    Eigen::VectorXd br(n);
    for (int r = 0; r < n; ++r) {
      if (q > 0) bg.row(r) = tangent_g.row(free[r]);
      br(r) = tangent_r(free[r]);
    }
    // G^T G, from each observation's own rows and columns.
    Eigen::MatrixXd gtg = Eigen::MatrixXd::Zero(q, q);
    for (size_t k = 0; geometry && k < geometry->per_observation.size(); ++k) {
      const RowMajor& g = geometry->per_observation[k];
      const Eigen::MatrixXd local = g.transpose() * g;
      const std::vector<int>& to = geometry->columns[k];
      for (size_t u = 0; u < to.size(); ++u)
        for (size_t w = 0; w < to.size(); ++w) gtg(to[u], to[w]) += local(int(u), int(w));
    }
    // The joint information over (free variables, estimated geometry), for
    // unit residual variance: the prior enters as s^2 C_e^-1.
    Eigen::MatrixXd hz(n + e, n + e);
    hz.topLeftCorner(n, n) = a;
    Eigen::VectorXd prior_pull = Eigen::VectorXd::Zero(e);
    if (e > 0) {
      hz.topRightCorner(n, e) = bg.leftCols(e);
      hz.bottomLeftCorner(e, n) = bg.leftCols(e).transpose();
      const Eigen::MatrixXd prior_information =
          geometry->prior.topLeftCorner(e, e).inverse() * geometry->residual_variance;
      hz.bottomRightCorner(e, e) = gtg.topLeftCorner(e, e) + prior_information;
      prior_pull = prior_information * geometry->offset;
    }
    const Eigen::LDLT<Eigen::MatrixXd> solve(hz);
    if (solve.info() != Eigen::Success || !solve.isPositive()) return out;
    const Eigen::MatrixXd hz_inverse = solve.solve(Eigen::MatrixXd::Identity(n + e, n + e));
    joint = hz_inverse.topLeftCorner(n, n);
    if (e > 0) {
      Eigen::VectorXd rhs(n + e);
      rhs << -br, -(gtr.head(e) + prior_pull);
      out.geometry_step = (hz_inverse * rhs).tail(e);
      out.geometry_estimate_covariance =
          hz_inverse.bottomRightCorner(e, e) * geometry->residual_variance;
    }
    // Propagated: the given lights' columns, then the prior-held variables'.
    if (l + hp > 0) {
      Eigen::MatrixXd bz = Eigen::MatrixXd::Zero(n + e, l + hp);
      Eigen::MatrixXd spread = Eigen::MatrixXd::Zero(l + hp, l + hp);
      if (l > 0) {
        bz.block(0, 0, n, l) = bg.rightCols(l);
        if (e > 0) bz.block(n, 0, e, l) = gtg.block(0, e, e, l);
        spread.topLeftCorner(l, l) = geometry->prior.bottomRightCorner(l, l);
      }
      for (int k = 0; k < hp; ++k) {
        const int slot = held_priors[size_t(k)].first;
        for (int r = 0; r < n; ++r) bz(r, l + k) = h(free[r], slot);
        for (int r = 0; r < e; ++r) bz(n + r, l + k) = jtg(slot, r);
        spread(l + k, l + k) = held_priors[size_t(k)].second;
      }
      const Eigen::MatrixXd az = (hz_inverse * bz).topRows(n);
      added = az * spread * az.transpose();
    }
  }
  const Eigen::MatrixXd full = to_tangent(joint);
  out.covariance = full.topLeftCorner<kNumMaterialParameters, kNumMaterialParameters>();
  for (size_t k = 0; k < lights.size(); ++k) {
    const int o = kNumMaterialParameters + 2 * int(k);
    out.light_covariance.push_back(full.block<2, 2>(o, o));
  }
  const Eigen::MatrixXd added_full = to_tangent(added);
  out.geometry_covariance =
      added_full.topLeftCorner<kNumMaterialParameters, kNumMaterialParameters>();
  for (size_t k = 0; k < lights.size(); ++k) {
    const int o = kNumMaterialParameters + 2 * int(k);
    out.light_geometry_covariance.push_back(added_full.block<2, 2>(o, o));
  }
  out.ok = true;
  return out;
}

}  // namespace ctfit
