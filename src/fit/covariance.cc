// The Gauss-Newton covariance of a fit's variables, jointly with the estimated
// circles and with the given lights and held priors propagated (covariance.h).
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

// One residual block's residuals and Jacobian, its columns placed in the
// ambient coordinates (`place`: local column -> ambient column).
struct BlockJacobian {
  std::vector<double> residuals;
  RowMajor j;
  std::vector<int> place;
};

// False where the cost function rejects the point.
template <typename OffsetOf>
bool EvaluateBlock(ceres::Problem& problem,
                   ceres::ResidualBlockId block,
                   const OffsetOf& offset_of,
                   BlockJacobian* out) {
  std::vector<double*> parameter_blocks;
  problem.GetParameterBlocksForResidualBlock(block, &parameter_blocks);
  const ceres::CostFunction* cost = problem.GetCostFunctionForResidualBlock(block);
  const int rows = cost->num_residuals();
  const std::vector<int32_t>& sizes = cost->parameter_block_sizes();
  out->residuals.resize(rows);
  std::vector<std::vector<double>> jacobian(sizes.size());
  std::vector<double*> jacobians(sizes.size());
  int columns = 0;
  for (size_t p = 0; p < sizes.size(); ++p) {
    jacobian[p].resize(size_t(rows) * sizes[p]);
    jacobians[p] = jacobian[p].data();
    columns += sizes[p];
  }
  std::vector<const double*> parameters(parameter_blocks.begin(), parameter_blocks.end());
  if (!cost->Evaluate(parameters.data(), out->residuals.data(), jacobians.data())) return false;
  out->j.resize(rows, columns);
  out->place.clear();
  for (size_t p = 0, col = 0; p < sizes.size(); ++p) {
    out->j.middleCols(col, sizes[p]) =
        Eigen::Map<const RowMajor>(jacobian[p].data(), rows, sizes[p]);
    const int offset = offset_of(parameter_blocks[p]);
    for (int c = 0; c < sizes[p]; ++c) out->place.push_back(offset + c);
    col += sizes[p];
  }
  return true;
}

// Each block's observation and first row within it in the geometry
// Jacobian: blocks are added observation by observation, in order
// (material_problem.h).
std::vector<std::pair<int, int>> GeometryRows(ceres::Problem& problem,
                                              const std::vector<ceres::ResidualBlockId>& blocks,
                                              const GeometryJacobian& geometry) {
  std::vector<std::pair<int, int>> block_rows(blocks.size(), {0, 0});
  size_t k = 0;
  int row = 0;
  for (size_t b = 0; b < blocks.size(); ++b) {
    while (k < geometry.per_observation.size() && row >= int(geometry.per_observation[k].rows())) {
      ++k;
      row = 0;
    }
    if (k == geometry.per_observation.size())
      throw std::logic_error("covariance: geometry rows do not match");
    block_rows[b] = {int(k), row};
    row += problem.GetCostFunctionForResidualBlock(blocks[b])->num_residuals();
  }
  return block_rows;
}

// One thread's sums: J^T J, J^T r, J^T G and G^T r.
struct PartialSums {
  PartialSums(int dims, int q)
      : jtj(Eigen::MatrixXd::Zero(dims, dims)),
        jtr(Eigen::VectorXd::Zero(dims)),
        jtg(Eigen::MatrixXd::Zero(dims, q)),
        gtr(Eigen::VectorXd::Zero(q)) {}
  Eigen::MatrixXd jtj;
  Eigen::VectorXd jtr;
  Eigen::MatrixXd jtg;
  Eigen::VectorXd gtr;
};

// Scatters one block's small products into the sums; with `geometry`, its
// rows [row, row + rows) of observation k's geometry Jacobian too.
void AddBlock(const BlockJacobian& block,
              const GeometryJacobian* geometry,
              std::pair<int, int> geometry_rows,
              PartialSums* sums) {
  const RowMajor& j = block.j;
  const int rows = int(j.rows()), columns = int(j.cols());
  const Eigen::Map<const Eigen::VectorXd> r(block.residuals.data(), rows);
  const std::vector<int>& place = block.place;
  const Eigen::MatrixXd local = j.transpose() * j;
  const Eigen::VectorXd local_r = j.transpose() * r;
  for (int a = 0; a < columns; ++a) {
    sums->jtr(place[a]) += local_r(a);
    for (int c = 0; c < columns; ++c) sums->jtj(place[a], place[c]) += local(a, c);
  }
  if (!geometry) return;
  const auto [k, row] = geometry_rows;
  const RowMajor& g = geometry->per_observation[size_t(k)];
  const Eigen::MatrixXd local_g = j.transpose() * g.middleRows(row, rows);
  const std::vector<int>& to = geometry->columns[size_t(k)];
  for (int a = 0; a < columns; ++a)
    for (int c = 0; c < int(to.size()); ++c) sums->jtg(place[a], to[size_t(c)]) += local_g(a, c);
  const Eigen::VectorXd local_gr = g.middleRows(row, rows).transpose() * r;
  for (int c = 0; c < int(to.size()); ++c) sums->gtr(to[size_t(c)]) += local_gr(c);
}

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
  const int q = geometry ? geometry->size() : 0;
  const std::vector<std::pair<int, int>> block_rows =
      geometry ? GeometryRows(problem, blocks, *geometry)
               : std::vector<std::pair<int, int>>(blocks.size(), {0, 0});
  threads = std::max(1, std::min<int>(threads, int(blocks.size())));
  std::vector<PartialSums> partial(threads, PartialSums(dims, q));
  auto accumulate = [&](int t) {
    BlockJacobian block;
    for (size_t b = t; b < blocks.size(); b += threads) {
      if (EvaluateBlock(problem, blocks[b], offset_of, &block))
        AddBlock(block, geometry, block_rows[b], &partial[t]);
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(accumulate, t);
  accumulate(0);
  for (auto& th : pool) th.join();
  PartialSums total(dims, q);
  for (int t = 0; t < threads; ++t) {
    total.jtj += partial[t].jtj;
    total.jtr += partial[t].jtr;
    total.jtg += partial[t].jtg;
    total.gtr += partial[t].gtr;
  }
  *jtj = total.jtj;
  *jtr = total.jtr;
  if (jtg) *jtg = total.jtg;
  if (gtr) *gtr = total.gtr;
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

// Into tangent coordinates: the identity for the material (held entries are
// dropped later), each light's PlusJacobian (3 x 2) at its value.
Eigen::MatrixXd TangentBasis(ceres::Problem& problem,
                             const std::vector<double*>& lights,
                             int ambient) {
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
  return p;
}

// The normal equations in tangent coordinates, and which of them are free.
struct Information {
  Eigen::MatrixXd h;              // p^T J^T J p, all tangent coordinates
  Eigen::MatrixXd a;              // h over the free coordinates
  std::vector<int> free;          // free tangent coordinates
  std::vector<double> magnitude;  // a typical size of each free variable
  int tangent = 0;
  int n() const { return int(free.size()); }
  // A matrix over the free coordinates, placed in all tangent coordinates.
  Eigen::MatrixXd ToTangent(const Eigen::MatrixXd& m) const {
    Eigen::MatrixXd full = Eigen::MatrixXd::Zero(tangent, tangent);
    for (int r = 0; r < n(); ++r)
      for (int c = 0; c < n(); ++c) full(free[r], free[c]) = m(r, c);
    return full;
  }
};

// Free: the material block's slots that are not held (the slots past the
// block, a model's unused or tied ones, never are), and the lights' tangents.
Information FreeInformation(const Eigen::MatrixXd& h,
                            const double* variables,
                            int block_size,
                            const std::vector<int>& fixed,
                            int tangent) {
  Information info;
  info.h = h;
  info.tangent = tangent;
  for (int i = 0; i < kNumMaterialParameters; ++i) {
    if (i < block_size && std::find(fixed.begin(), fixed.end(), i) == fixed.end()) {
      info.free.push_back(i);
      info.magnitude.push_back(std::max(std::abs(variables[i]), 1e-3));
    }
  }
  for (int i = kNumMaterialParameters; i < tangent; ++i) {
    info.free.push_back(i);
    info.magnitude.push_back(1.0);  // radians
  }
  const int n = info.n();
  info.a.resize(n, n);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) info.a(r, c) = h(info.free[r], info.free[c]);
  return info;
}

// The inverse of the free information, or false where it is rank deficient.
bool InvertInformation(const Information& info,
                       Eigen::MatrixXd* inverse,
                       double* reciprocal_condition) {
  const Eigen::MatrixXd& a = info.a;
  const int n = info.n();
  // Jacobi scaling first, so the condition number speaks of the parameters'
  // information, not of their units.
  Eigen::VectorXd scale = a.diagonal().cwiseMax(0.0).cwiseSqrt();
  // A variable whose relative change moves the pixels by round-off only (e.g.
  // eta where F is one constant) is undetermined; Jacobi scaling would blow
  // its round-off derivative up to look like information.
  Eigen::VectorXd sensitivity(n);
  for (int r = 0; r < n; ++r) sensitivity(r) = scale(r) * info.magnitude[r];
  constexpr double kMinRelativeSensitivity = 1e-8;
  if ((sensitivity.array() <= kMinRelativeSensitivity * sensitivity.maxCoeff()).any()) return false;
  scale = scale.cwiseInverse();
  const Eigen::MatrixXd b = scale.asDiagonal() * a * scale.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(b);
  const double lo = eig.eigenvalues().minCoeff(), hi = eig.eigenvalues().maxCoeff();
  *reciprocal_condition = hi > 0 ? lo / hi : 0.0;
  constexpr double kMinReciprocalCondition = 1e-14;
  if (!(*reciprocal_condition > kMinReciprocalCondition)) return false;
  *inverse = scale.asDiagonal() *
             (eig.eigenvectors() * eig.eigenvalues().cwiseInverse().asDiagonal() *
              eig.eigenvectors().transpose()) *
             scale.asDiagonal();
  return true;
}

// G^T G, from each observation's own rows and columns.
Eigen::MatrixXd GeometryGram(const GeometryJacobian* geometry, int q) {
  Eigen::MatrixXd gtg = Eigen::MatrixXd::Zero(q, q);
  for (size_t k = 0; geometry && k < geometry->per_observation.size(); ++k) {
    const RowMajor& g = geometry->per_observation[k];
    const Eigen::MatrixXd local = g.transpose() * g;
    const std::vector<int>& to = geometry->columns[k];
    for (size_t u = 0; u < to.size(); ++u)
      for (size_t w = 0; w < to.size(); ++w) gtg(to[u], to[w]) += local(int(u), int(w));
  }
  return gtg;
}

// The sums NormalEquations returns, for the geometry's part.
struct GeometrySums {
  const Eigen::MatrixXd& p;  // TangentBasis
  const Eigen::MatrixXd& jtg;
  const Eigen::VectorXd& jtr;
  const Eigen::VectorXd& gtr;
};

// The variables' covariance with the estimated geometry (the circles) solved
// jointly against its prior, and what the propagated geometry (given lights)
// and the prior-held variables add: `joint` and `added` over the free
// coordinates. False where the joint information is not positive definite.
bool WithGeometry(const Information& info,
                  const GeometrySums& sums,
                  const GeometryJacobian* geometry,
                  const std::vector<std::pair<int, double>>& held_priors,
                  Eigen::MatrixXd* joint,
                  Eigen::MatrixXd* added,
                  VariableCovariance* out) {
  const int n = info.n();
  const int q = geometry ? geometry->size() : 0, e = geometry ? geometry->estimated : 0, l = q - e;
  const int hp = int(held_priors.size());
  const Eigen::MatrixXd tangent_g = q > 0 ? Eigen::MatrixXd(sums.p.transpose() * sums.jtg)
                                          : Eigen::MatrixXd::Zero(info.tangent, 0);
  const Eigen::VectorXd tangent_r = sums.p.transpose() * sums.jtr;
  Eigen::MatrixXd bg(n, q);
  Eigen::VectorXd br(n);
  for (int r = 0; r < n; ++r) {
    if (q > 0) bg.row(r) = tangent_g.row(info.free[r]);
    br(r) = tangent_r(info.free[r]);
  }
  const Eigen::MatrixXd gtg = GeometryGram(geometry, q);
  // The joint information over (free variables, estimated geometry), for
  // unit residual variance: the prior enters as s^2 C_e^-1.
  Eigen::MatrixXd hz(n + e, n + e);
  hz.topLeftCorner(n, n) = info.a;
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
  if (solve.info() != Eigen::Success || !solve.isPositive()) return false;
  const Eigen::MatrixXd hz_inverse = solve.solve(Eigen::MatrixXd::Identity(n + e, n + e));
  *joint = hz_inverse.topLeftCorner(n, n);
  if (e > 0) {
    Eigen::VectorXd rhs(n + e);
    rhs << -br, -(sums.gtr.head(e) + prior_pull);
    out->geometry_step = (hz_inverse * rhs).tail(e);
    out->geometry_estimate_covariance =
        hz_inverse.bottomRightCorner(e, e) * geometry->residual_variance;
  }
  if (l + hp == 0) return true;
  // Propagated: the given lights' columns, then the prior-held variables'.
  Eigen::MatrixXd bz = Eigen::MatrixXd::Zero(n + e, l + hp);
  Eigen::MatrixXd spread = Eigen::MatrixXd::Zero(l + hp, l + hp);
  if (l > 0) {
    bz.block(0, 0, n, l) = bg.rightCols(l);
    if (e > 0) bz.block(n, 0, e, l) = gtg.block(0, e, e, l);
    spread.topLeftCorner(l, l) = geometry->prior.bottomRightCorner(l, l);
  }
  for (int k = 0; k < hp; ++k) {
    const int slot = held_priors[size_t(k)].first;
    for (int r = 0; r < n; ++r) bz(r, l + k) = info.h(info.free[r], slot);
    for (int r = 0; r < e; ++r) bz(n + r, l + k) = sums.jtg(slot, r);
    spread(l + k, l + k) = held_priors[size_t(k)].second;
  }
  const Eigen::MatrixXd az = (hz_inverse * bz).topRows(n);
  *added = az * spread * az.transpose();
  return true;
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
  const Eigen::MatrixXd p = TangentBasis(problem, lights, int(jtj.rows()));
  const int tangent = kNumMaterialParameters + 2 * int(lights.size());
  const Information info = FreeInformation(
      p.transpose() * jtj * p, variables, problem.ParameterBlockSize(variables), fixed, tangent);
  VariableCovariance out;
  const int n = info.n();
  if (n == 0) return out;
  Eigen::MatrixXd inverse;
  if (!InvertInformation(info, &inverse, &out.reciprocal_condition)) return out;
  out.noise_only =
      info.ToTangent(inverse).topLeftCorner<kNumMaterialParameters, kNumMaterialParameters>();
  Eigen::MatrixXd joint = inverse;  // the variables' block of the joint inverse
  Eigen::MatrixXd added = Eigen::MatrixXd::Zero(n, n);
  const int q = geometry ? geometry->size() : 0;
  if (q > 0 || !held_priors.empty()) {
    const GeometrySums sums{p, jtg, jtr, gtr};
    if (!WithGeometry(info, sums, geometry, held_priors, &joint, &added, &out)) return out;
  }
  const Eigen::MatrixXd full = info.ToTangent(joint);
  const Eigen::MatrixXd added_full = info.ToTangent(added);
  out.covariance = full.topLeftCorner<kNumMaterialParameters, kNumMaterialParameters>();
  out.geometry_covariance =
      added_full.topLeftCorner<kNumMaterialParameters, kNumMaterialParameters>();
  for (size_t k = 0; k < lights.size(); ++k) {
    const int o = kNumMaterialParameters + 2 * int(k);
    out.light_covariance.push_back(full.block<2, 2>(o, o));
    out.light_geometry_covariance.push_back(added_full.block<2, 2>(o, o));
  }
  out.ok = true;
  return out;
}

}  // namespace ctfit
