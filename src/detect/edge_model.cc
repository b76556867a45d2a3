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

EdgeModel::Window EdgeModel::Samples(const std::vector<double>& profile,
                                     double t0,
                                     double step,
                                     double center,
                                     double window) const {
  Window w;
  w.step = step;
  for (size_t i = 0; i < profile.size(); ++i) {
    const double t = t0 + double(i) * step;
    if (std::abs(t - center) > window || !std::isfinite(profile[i])) continue;
    w.t.push_back(t);
    w.p.push_back(profile[i]);
  }
  return w;
}

EdgeModel::WindowFit EdgeModel::Fit(
    const Window& w, double e, double g, bool unlit, bool want_z) const {
  using Vector = Eigen::Matrix<double, kNumBasis, 1>;
  Eigen::Matrix<double, kNumBasis, kNumBasis> ata =
      Eigen::Matrix<double, kNumBasis, kNumBasis>::Zero();
  Vector atb = Vector::Zero();
  double bb = 0.0;
  const int n = int(w.t.size());
  for (int i = 0; i < n; ++i) {
    Vector b;
    Basis(w.t[i] - e, b.data());
    if (g > 0) {
      double shifted[kNumBasis];
      Basis(w.t[i] - e + g, shifted);
      b[3] = shifted[3];
      b[4] = shifted[4];
    }
    ata.selfadjointView<Eigen::Lower>().rankUpdate(b);
    atb += b * w.p[i];
    bb += w.p[i] * w.p[i];
  }
  ata = ata.selfadjointView<Eigen::Lower>();
  ata.diagonal().array() += 1e-9 * ata.diagonal().maxCoeff();
  const auto ldlt = ata.ldlt();
  const Vector a = ldlt.solve(atb);
  WindowFit fit;
  fit.sse = std::max(0.0, bb - 2 * a.dot(atb) + a.dot(ata * a));
  if (!want_z || n <= kNumBasis) return fit;
  // Samples closer than the blur do not carry independent noise: the
  // residuals' variance counts once per noise-equivalent length of the
  // blur, not once per sample. White noise smoothed by a Gaussian of sigma
  // has the autocorrelation exp(-tau^2 / (4 sigma^2)), whose integral over
  // tau is 2 sqrt(pi) sigma (px); samples are `step` px apart.
  const double correlated = std::max(1.0, 2 * std::sqrt(M_PI) * sigma_ / w.step);
  const double variance = correlated * fit.sse / (n - kNumBasis);
  if (!(variance > 0)) return fit;
  // The terms that change at the edge: the step, and where the rim is lit
  // the shading's sqrt onset (on an unlit rim the shading starts at the
  // kink, which at g = 0 would pass for a lit rim's onset).
  const Eigen::MatrixXd covariance =
      ldlt.solve(Eigen::Matrix<double, kNumBasis, kNumBasis>::Identity());
  if (unlit) {
    fit.rim_z = std::abs(a[1]) / std::sqrt(variance * covariance(1, 1));
  } else {
    const Eigen::Vector2d rim(a[1], a[3]);
    Eigen::Matrix2d c;
    c << covariance(1, 1), covariance(1, 3), covariance(3, 1), covariance(3, 3);
    fit.rim_z = std::sqrt(std::max(0.0, rim.dot(c.ldlt().solve(rim)) / variance));
  }
  return fit;
}

double EdgeModel::RimZ(const std::vector<double>& profile,
                       double t0,
                       double step,
                       double center,
                       double window,
                       double edge,
                       double terminator_px) const {
  const Window w = Samples(profile, t0, step, center, window);
  if (w.t.size() < size_t(2 * kNumBasis)) return 0.0;
  return Fit(w, edge, terminator_px, terminator_px > 0, true).rim_z;
}

std::optional<EdgeModel::UnlitEdge> EdgeModel::LocateUnlitEdge(const std::vector<double>& profile,
                                                               double t0,
                                                               double step,
                                                               double center,
                                                               double search,
                                                               double window,
                                                               double gap_guess_px) const {
  const Window w = Samples(profile, t0, step, center, window);
  if (w.t.size() < size_t(2 * kNumBasis) || !(gap_guess_px > 0)) return std::nullopt;
  const double lo = center - search, hi = center + search;
  // Coarse to fine: e alone at the guessed g over the whole search; then e
  // and g together around it; then both finely.
  double best_e = 0, best_g = 0;
  WindowFit best{std::numeric_limits<double>::infinity(), 0.0};
  auto consider = [&](double e, double g) {
    if (e < lo || e > hi || g < 0) return;
    const WindowFit fit = Fit(w, e, g, true, false);
    if (fit.sse < best.sse) best = fit, best_e = e, best_g = g;
  };
  for (double e = lo; e <= hi + 1e-9; e += 0.25) consider(e, gap_guess_px);
  const double e0 = best_e;
  for (double e = e0 - 0.5; e <= e0 + 0.5 + 1e-9; e += 0.125)
    for (int j = 0; j <= 16; ++j) consider(e, 0.125 * j * gap_guess_px);
  const double g1 = best_g, e1 = best_e, dg = 0.0625 * gap_guess_px;
  for (double g = std::max(0.0, g1 - 2 * dg); g <= g1 + 2 * dg + 1e-9; g += dg)
    for (double e = e1 - 0.125; e <= e1 + 0.125 + 1e-9; e += 0.03125) consider(e, g);
  if (!std::isfinite(best.sse) || best_e <= lo || best_e >= hi) return std::nullopt;
  // The vertex of the parabola through the best e and its neighbours.
  const double h = 0.03125;
  const double below = Fit(w, best_e - h, best_g, true, false).sse;
  const double above = Fit(w, best_e + h, best_g, true, false).sse;
  const double curvature = below - 2 * best.sse + above;
  const double offset = curvature > 0 ? 0.5 * (below - above) / curvature : 0.0;
  const double edge = best_e + std::clamp(offset, -0.5, 0.5) * h;
  return UnlitEdge{edge, best_g, Fit(w, edge, best_g, true, true).rim_z};
}

}  // namespace ctfit
