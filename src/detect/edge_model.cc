// The blurred silhouette-profile model and its edge search (edge_model.h).
#include "ctfit/detect/edge_model.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace ctfit {
namespace {
double Phi(double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); }
double GaussianPdf(double z) { return std::exp(-0.5 * z * z) / std::sqrt(2.0 * M_PI); }
}  // namespace

EdgeModel::EdgeModel(double sigma_px) : sigma_(sigma_px), table_x0_(-12.0), table_step_(0.01) {
  // g(x) = int_0^inf sqrt(u) N(x + u; sigma) du by the midpoint rule on a
  // fine grid u_j = (j + 1/2) du: smooth and finite, unlike the kink it
  // blurs. With du half the table's step, x_i + u_j = x0 + (2 i + j + 1/2) du
  // falls on one grid for every entry, so the Gaussian is evaluated once per
  // grid point rather than once per term (which took most of a first
  // detection's time).
  const int n = int(24.0 / table_step_) + 1;
  sqrt_table_.resize(n);
  const double du = 0.5 * table_step_;
  // The Gaussian is negligible beyond 8 sigma of u = -x.
  const int reach = int(std::ceil(8 * sigma_ / du));
  const int max_j = 2 * (n - 1) + reach + 1;  // u_j <= -x0 + 8 sigma
  std::vector<double> root(size_t(max_j) + 1), gauss(size_t(2 * (n - 1) + max_j) + 1);
  for (int j = 0; j <= max_j; ++j) root[j] = std::sqrt((j + 0.5) * du);
  for (size_t k = 0; k < gauss.size(); ++k)
    gauss[k] = GaussianPdf((table_x0_ + (double(k) + 0.5) * du) / sigma_) / sigma_ * du;
  for (int i = 0; i < n; ++i) {
    // x_i + u_j within 8 sigma of 0: j from -2 i - x0 / du - reach on.
    const int centre = int(std::lround(-table_x0_ / du)) - 2 * i;
    const int j0 = std::max(0, centre - reach), j1 = std::min(max_j, centre + reach);
    double sum = 0.0;
    for (int j = j0; j <= j1; ++j) sum += root[j] * gauss[size_t(2 * i + j)];
    sqrt_table_[i] = sum;
  }
  // Tabulate all basis functions: LocateEdge evaluates them for every sample
  // at every trial edge, where erfc/exp would be a large share of detection.
  basis_table_.resize(size_t(n) * kNumBasis);
  for (int i = 0; i < n; ++i)
    ExactBasis(table_x0_ + i * table_step_, &basis_table_[size_t(i) * kNumBasis]);
}

void EdgeModel::Basis(double x, double out[kNumBasis]) const {
  const double f = (x - table_x0_) / table_step_;
  const int last = int(sqrt_table_.size()) - 1;
  if (f <= 0 || f >= last) {
    ExactBasis(x, out);
    return;
  }
  const int i = int(f);
  const double a = f - i;
  const double* lo = &basis_table_[size_t(i) * kNumBasis];
  const double* hi = lo + kNumBasis;
  for (int k = 0; k < kNumBasis; ++k) out[k] = (1 - a) * lo[k] + a * hi[k];
}

void EdgeModel::ExactBasis(double x, double out[kNumBasis]) const {
  const double z = x / sigma_;
  out[0] = 1.0;
  out[1] = Phi(z);                                // K * H(x)
  out[2] = x * Phi(z) + sigma_ * GaussianPdf(z);  // K * x H(x)
  const double f = (x - table_x0_) / table_step_;
  if (f <= 0) {
    out[3] = std::sqrt(std::max(0.0, -x));
  } else if (f >= double(sqrt_table_.size() - 1)) {
    out[3] = 0.0;
  } else {
    const int i = int(f);
    const double a = f - i;
    out[3] = (1 - a) * sqrt_table_[i] + a * sqrt_table_[i + 1];  // K * sqrt(-x) H(-x)
  }
  out[4] = -x * Phi(-z) + sigma_ * GaussianPdf(z);  // K * (-x) H(-x)
}

double EdgeModel::LocateEdge(const std::vector<double>& profile,
                             double t0,
                             double step,
                             double center,
                             double search,
                             double window) const {
  const double kScanStep = 0.05;
  const int scans = int(std::round(2 * search / kScanStep)) + 1;
  std::vector<double> sse(scans, std::numeric_limits<double>::infinity());
  // The window stays where the search started: every e is judged on the
  // same samples, or a window sliding onto flat background would lower the
  // error by itself. So the samples, and their sum of squares, are found once.
  std::vector<int> used;
  double bb = 0.0;
  for (size_t i = 0; i < profile.size(); ++i) {
    const double t = t0 + double(i) * step;
    if (std::abs(t - center) > window || !std::isfinite(profile[i])) continue;
    used.push_back(int(i));
    bb += profile[i] * profile[i];
  }
  if (used.size() < size_t(2 * kNumBasis)) return std::numeric_limits<double>::quiet_NaN();
  // Where the sampling step is a whole number of scan steps (the detector's
  // 0.25 px is five), every t_i - e lies on one grid of spacing kScanStep:
  // the basis is evaluated once per grid point, not once per sample and trial.
  const double ratio = step / kScanStep;
  const int stride = int(std::lround(ratio));
  const bool on_grid = stride >= 1 && std::abs(ratio - stride) < 1e-9;
  std::vector<double> grid;
  const double grid_x0 = t0 + used.front() * step - (center - search) - (scans - 1) * kScanStep;
  if (on_grid) {
    grid.resize(size_t((used.back() - used.front()) * stride + scans) * kNumBasis);
    for (size_t j = 0; j < grid.size() / kNumBasis; ++j)
      Basis(grid_x0 + double(j) * kScanStep, &grid[j * kNumBasis]);
  }
  Eigen::Matrix<double, kNumBasis, kNumBasis> ata;
  Eigen::Matrix<double, kNumBasis, 1> atb;
  double own[kNumBasis];
  for (int k = 0; k < scans; ++k) {
    const double e = center - search + k * kScanStep;
    // Sums in locals (the lower triangle, column by column, then b^T p),
    // which the compiler keeps in registers.
    double sums[kNumBasis * (kNumBasis + 1) / 2 + kNumBasis] = {};
    for (const int i : used) {
      const double* b = own;
      if (on_grid)
        b = &grid[size_t((i - used.front()) * stride + scans - 1 - k) * kNumBasis];
      else
        Basis(t0 + double(i) * step - e, own);
      int n = 0;
      for (int col = 0; col < kNumBasis; ++col)
        for (int row = col; row < kNumBasis; ++row) sums[n++] += b[row] * b[col];
      for (int col = 0; col < kNumBasis; ++col) sums[n++] += b[col] * profile[i];
    }
    int n = 0;
    for (int col = 0; col < kNumBasis; ++col)
      for (int row = col; row < kNumBasis; ++row) ata(row, col) = ata(col, row) = sums[n++];
    for (int col = 0; col < kNumBasis; ++col) atb[col] = sums[n++];
    // A small ridge: a term the data do not excite (no step, no slope) must
    // not make the solve singular.
    const double ridge = 1e-9 * ata.diagonal().maxCoeff();
    ata.diagonal().array() += ridge;
    const Eigen::Matrix<double, kNumBasis, 1> a = ata.ldlt().solve(atb);
    sse[k] = bb - 2 * a.dot(atb) + a.dot(ata * a);
  }
  int best = -1;
  for (int k = 0; k < scans; ++k) {
    if (std::isfinite(sse[k]) && (best < 0 || sse[k] < sse[best])) best = k;
  }
  if (best <= 0 || best >= scans - 1) return std::numeric_limits<double>::quiet_NaN();
  const double ym = sse[best - 1], y0 = sse[best], yp = sse[best + 1];
  const double curvature = ym - 2 * y0 + yp;
  const double offset = curvature > 0 ? 0.5 * (ym - yp) / curvature : 0.0;
  return center - search + (best + std::max(-0.5, std::min(0.5, offset))) * kScanStep;
}

}  // namespace ctfit
