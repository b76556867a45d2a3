#pragma once
// A residual block posed to the solver by a square root of its normal
// equations instead of by its rows.
//
// Levenberg-Marquardt with a dense normal-equations solver reads a block's
// residuals r (m rows) and Jacobian J (m x n) only through J^T J, J^T r and
// r^T r: the step, the model's cost change, the Jacobi scaling, the gradient
// and the cost. Any n + 1 rows [Jc rc] with the same Gram matrix
//   G = [J r]^T [J r]   ((n + 1) x (n + 1))
// give it the same numbers. They are the rows of R = D^(1/2) L^T P, from the
// pivoted factorisation G = P^T L D L^T P, which a positive semidefinite G
// always has (a column of zeros, a block in shadow, is fine). The solver then
// holds n + 1 rows per block (10 for Cook-Torrance) instead of 3 per pixel
// (768), and its dense Jacobian shrinks by as much. Residuals alone (a trial
// step's cost) are one row, |r|, and n zeros: the same cost.
//
// Only for the solve: the covariance needs each pixel's row against the
// geometry's (covariance.h), so it evaluates the inner cost function.

#include <ceres/ceres.h>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <vector>

namespace ctfit {

class GramRootCost final : public ceres::CostFunction {
 public:
  // inner: a cost function of one parameter block; not owned, must outlive
  // this one.
  explicit GramRootCost(const ceres::CostFunction* inner)
      : inner_(inner), n_(inner->parameter_block_sizes().at(0)) {
    set_num_residuals(n_ + 1);
    mutable_parameter_block_sizes()->push_back(n_);
  }

  bool Evaluate(double const* const* parameters,
                double* residuals,
                double** jacobians) const override {
    const int m = inner_->num_residuals();
    // Per thread: Ceres may evaluate blocks in parallel.
    thread_local std::vector<double> r, j;
    r.resize(size_t(m));
    double* jacobian = jacobians ? jacobians[0] : nullptr;
    if (jacobian == nullptr) {
      if (!inner_->Evaluate(parameters, r.data(), nullptr)) return false;
      double sum = 0.0;
      for (double v : r) sum += v * v;
      residuals[0] = std::sqrt(sum);
      std::fill(residuals + 1, residuals + n_ + 1, 0.0);
      return true;
    }
    j.resize(size_t(m) * size_t(n_));
    double* inner_jacobians[] = {j.data()};
    if (!inner_->Evaluate(parameters, r.data(), inner_jacobians)) return false;
    const Matrix root = GramRoot(r.data(), j.data(), m);
    for (int a = 0; a <= n_; ++a) {
      residuals[a] = root(a, n_);
      for (int c = 0; c < n_; ++c) jacobian[a * n_ + c] = root(a, c);
    }
    return true;
  }

 private:
  // Up to 13 variables and the residual column, on the stack.
  static constexpr int kMaxColumns = 14;
  using Matrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxColumns, kMaxColumns>;
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

  // R with R^T R = [J r]^T [J r]. The factorisation runs on the Gram matrix
  // scaled to a unit diagonal, so that its round-off is relative to each
  // column's own size (the specular columns of a block far from the
  // highlight are many orders below its diffuse ones); pivots that round-off
  // leaves below zero are zero.
  Matrix GramRoot(const double* r, const double* j, int m) const {
    const Eigen::Map<const RowMajor> jm(j, m, n_);
    const Eigen::Map<const Eigen::VectorXd> rm(r, m);
    Matrix gram(n_ + 1, n_ + 1);
    gram.topLeftCorner(n_, n_).noalias() = jm.transpose() * jm;
    gram.topRightCorner(n_, 1).noalias() = jm.transpose() * rm;
    gram.bottomLeftCorner(1, n_) = gram.topRightCorner(n_, 1).transpose();
    gram(n_, n_) = rm.squaredNorm();
    Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxColumns, 1> size(n_ + 1);
    for (int i = 0; i <= n_; ++i) size(i) = gram(i, i) > 0 ? std::sqrt(gram(i, i)) : 1.0;
    const Matrix unit = size.cwiseInverse().asDiagonal() * gram * size.cwiseInverse().asDiagonal();
    const Eigen::LDLT<Matrix> ldlt(unit);
    const auto d = ldlt.vectorD().cwiseMax(0.0).cwiseSqrt();
    Matrix p = Matrix::Identity(n_ + 1, n_ + 1);
    p = ldlt.transpositionsP() * p;  // P as a matrix, as Eigen reconstructs it
    return d.asDiagonal() * Matrix(ldlt.matrixU()) * p * size.asDiagonal();
  }

  const ceres::CostFunction* inner_;
  int n_;
};

}  // namespace ctfit
