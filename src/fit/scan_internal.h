#pragma once
// What the start's scans share (initialize.cc, second_lobe_scan.cc): the
// scanned pixels' cosines and values, and the non-negative least squares of
// the linear weights in each cell.

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <utility>
#include <vector>

#include "ctfit/fit/initialize.h"

namespace ctfit::fit_internal {

// The scanned pixels (censored ones left out): cosines, and 3 values each.
struct ScanTables {
  std::vector<ShadingCosines<double>> cosines;
  std::vector<double> value;
  size_t size() const { return cosines.size(); }
};

// The pixels the scan works through at a time (they stay in cache).
inline constexpr int kScanChunk = 1024;

// The lobe factor of a model's scan at each pixel and grid roughness,
// chunks[c](i, a) = Lobe(cosines[c kScanChunk + i], ms[a]): the scan's costliest
// table (an exp per entry), and the same for every scan of the same pixels on
// the same grid, which the tone check's scans are (other values, or eta
// held). A scan takes the kept table when pixels, grid and lobe match
// exactly, so its results do not depend on whether it was kept.
struct ScanLobeTable {
  using Lobe = double (*)(const ShadingCosines<double>&, double);
  Lobe lobe = nullptr;
  std::vector<ShadingCosines<double>> cosines;
  std::vector<double> ms;
  std::vector<Eigen::MatrixXd> chunks;  // kScanChunk x ms.size() each; the last one's top rows used

  bool Matches(Lobe l, const ScanTables& t, const std::vector<double>& grid) const {
    if (l != lobe || grid != ms || t.cosines.size() != cosines.size()) return false;
    for (size_t i = 0; i < cosines.size(); ++i) {
      const ShadingCosines<double>& a = cosines[i];
      const ShadingCosines<double>& b = t.cosines[i];
      if (a.n_dot_l != b.n_dot_l || a.n_dot_v != b.n_dot_v || a.n_dot_h != b.n_dot_h ||
          a.v_dot_h != b.v_dot_h)
        return false;
    }
    return true;
  }
};

// min x'Ax - 2b'x + ii with x >= 0 and held entries, by an active set: solve
// the free entries, clamp the most negative to 0, repeat. Returns the
// squared error at x.
template <int N>
double SolveNonNegative(const Eigen::Matrix<double, N, N>& a,
                        const Eigen::Matrix<double, N, 1>& b,
                        double ii,
                        const std::array<std::optional<double>, N>& held,
                        Eigen::Matrix<double, N, 1>* x) {
  std::array<bool, N> is_free;
  for (int j = 0; j < N; ++j) {
    is_free[j] = !held[j].has_value();
    (*x)(j) = held[j].value_or(0.0);
  }
  for (int round = 0; round <= N; ++round) {
    std::vector<int> f;
    for (int j = 0; j < N; ++j)
      if (is_free[j]) f.push_back(j);
    if (f.empty()) break;
    Eigen::MatrixXd af(f.size(), f.size());
    Eigen::VectorXd bf(f.size());
    for (size_t p = 0; p < f.size(); ++p) {
      bf(p) = b(f[p]);
      for (int k = 0; k < N; ++k)
        if (!is_free[k]) bf(p) -= a(f[p], k) * (*x)(k);
      for (size_t q = 0; q < f.size(); ++q) af(p, q) = a(f[p], f[q]);
    }
    // A tiny ridge keeps the solve defined when a column vanishes (e.g. no
    // specular anywhere for this cell).
    const double ridge = 1e-12 * std::max(1.0, af.diagonal().cwiseAbs().maxCoeff());
    af.diagonal().array() += ridge;
    const Eigen::VectorXd xf = af.ldlt().solve(bf);
    int worst = -1;
    double worst_value = 0.0;
    for (size_t p = 0; p < f.size(); ++p) {
      (*x)(f[p]) = xf(p);
      if (!(xf(p) >= worst_value)) {
        worst = f[p];
        worst_value = std::isfinite(xf(p)) ? xf(p) : -std::numeric_limits<double>::infinity();
      }
    }
    if (worst < 0) break;
    is_free[worst] = false;
    (*x)(worst) = 0.0;
  }
  return std::max(0.0, ii - 2.0 * b.dot(*x) + x->dot(a * (*x)));
}

// How many of the fit's pixels a scan takes (Subsample: every k-th, and the
// brightest percent, so a highlight keeps all its pixels). Fewer (16k) let
// a noiseless round trip's scan choose the metal-like basin.
inline constexpr size_t kScanPixels = 40000;

// InitializeByGridScan (initialize.h) of the pixels `scanned` as given (the
// fit's samples subsampled to kScanPixels), taking its lobe table from *kept
// when it matches and leaving its own there.
GridScanResult GridScan(const std::vector<PixelSamples>& scanned,
                        const FixedParameters& fixed,
                        FresnelAngle angle,
                        bool colored_specular,
                        ModelKind model,
                        ScanLobeTable* kept);

// cook-torrance-2's start from the one-lobe scan's candidates (materials in
// the shared slots, best first): for each, the pair (m1 <= m2) of the
// roughness grid `ms` at its eta with both lobes' weights, kd and ambient
// solved non-negatively. Returns (squared error, material) per candidate,
// best first; *cells counts the pairs evaluated.
std::vector<std::pair<double, MaterialVector>> ScanSecondLobe(
    const ScanTables& tables,
    const FixedParameters& fixed,
    FresnelAngle angle,
    const std::vector<double>& ms,
    const std::vector<std::pair<double, MaterialVector>>& one_lobe,
    int* cells);

}  // namespace ctfit::fit_internal
