// The fit's start: a grid scan over (m, eta) with the linear weights solved
// non-negatively in closed form per cell (initialize.h).
#include "ctfit/fit/initialize.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "ctfit/brdf/cook_torrance.h"
#include "scan_internal.h"

namespace ctfit {
namespace {

// Linear unknowns x = (ks_r, kd_r, kd_g, kd_b, ambient_r, ambient_g,
// ambient_b, ks_g, ks_b): material parameters kParamKs .. kParamKsB,
// contiguous. With scalar ks, ks_r serves all three channels and the ks_g and
// ks_b unknowns are held (their columns are empty) and copied afterwards.
constexpr int kNumLinear = 9;
constexpr int kFirstLinear = kParamKs;
static_assert(kParamKsB - kParamKs + 1 == kNumLinear, "linear parameters are contiguous");
constexpr int kLinearKd = kParamKdR - kFirstLinear, kLinearAmbient = kParamAmbientR - kFirstLinear;
// Channel c's ks unknown.
constexpr int LinearKs(int c, bool colored_specular) {
  return (colored_specular ? KsParameter(c) : kParamKs) - kFirstLinear;
}

using Matrix9 = Eigen::Matrix<double, kNumLinear, kNumLinear>;
using Vector9 = Eigen::Matrix<double, kNumLinear, 1>;

// Sums from which the normal equations of every cell follow.
struct Moments {
  double n = 0, d = 0, dd = 0, s = 0, ss = 0, sd = 0;
  double i[3] = {0, 0, 0}, di[3] = {0, 0, 0}, si[3] = {0, 0, 0};
  double ii = 0;
};

void NormalEquations(const Moments& mo, bool colored_specular, Matrix9* a, Vector9* b) {
  a->setZero();
  b->setZero();
  for (int c = 0; c < 3; ++c) {
    const int ks = LinearKs(c, colored_specular), kd = kLinearKd + c, ambient = kLinearAmbient + c;
    (*a)(ks, ks) += mo.ss;
    (*a)(ks, kd) = (*a)(kd, ks) = mo.sd;
    (*a)(ks, ambient) = (*a)(ambient, ks) = mo.s;
    (*a)(kd, kd) = mo.dd;
    (*a)(kd, ambient) = (*a)(ambient, kd) = mo.d;
    (*a)(ambient, ambient) = mo.n;
    (*b)(ks) += mo.si[c];
    (*b)(kd) = mo.di[c];
    (*b)(ambient) = mo.i[c];
  }
}

double SolveNonNegative(const Matrix9& a,
                        const Vector9& b,
                        double ii,
                        const std::array<std::optional<double>, kNumLinear>& held,
                        Vector9* x) {
  return fit_internal::SolveNonNegative<kNumLinear>(a, b, ii, held, x);
}

std::array<std::optional<double>, kNumLinear> HeldLinear(const FixedParameters& fixed,
                                                         bool colored_specular) {
  std::array<std::optional<double>, kNumLinear> held;
  for (int j = 0; j < kNumLinear; ++j) held[j] = fixed[kFirstLinear + j];
  if (!colored_specular)
    held[LinearKs(1, true)] = held[LinearKs(2, true)] = 0.0;  // not unknowns: copies of ks_r
  return held;
}

std::vector<double> Grid(const std::optional<double>& fixed, std::vector<double> values) {
  if (fixed) return {*fixed};
  return values;
}

}  // namespace

namespace {

// The sums that do not depend on the specular factor: the same for every
// (m, eta) cell, so the scan computes them once.
Moments DiffuseMoments(const std::vector<double>& diffuse, const std::vector<double>& value) {
  Moments mo;
  for (size_t i = 0; i < diffuse.size(); ++i) {
    const double d = diffuse[i];
    mo.n += 1;
    mo.d += d;
    mo.dd += d * d;
    for (int c = 0; c < 3; ++c) {
      const double v = value[3 * i + c];
      mo.i[c] += v;
      mo.di[c] += d * v;
      mo.ii += v * v;
    }
  }
  return mo;
}

// `base` completed with the sums over the specular factor s_i = specular(i).
template <typename Specular>
Moments WithSpecular(Moments mo,
                     const std::vector<double>& diffuse,
                     const std::vector<double>& value,
                     const Specular& specular) {
  for (size_t i = 0; i < diffuse.size(); ++i) {
    const double s = specular(i);
    mo.s += s;
    mo.ss += s * s;
    mo.sd += s * diffuse[i];
    for (int c = 0; c < 3; ++c) mo.si[c] += s * value[3 * i + c];
  }
  return mo;
}

double SolveFromMoments(const Moments& mo,
                        const FixedParameters& fixed,
                        bool colored_specular,
                        MaterialVector* params) {
  Matrix9 a;
  Vector9 b;
  NormalEquations(mo, colored_specular, &a, &b);
  Vector9 x;
  const double sse = SolveNonNegative(a, b, mo.ii, HeldLinear(fixed, colored_specular), &x);
  for (int j = 0; j < kNumLinear; ++j) (*params)[kFirstLinear + j] = x(j);
  if (!colored_specular) (*params)[kParamKsG] = (*params)[kParamKsB] = (*params)[kParamKs];
  return sse;
}

}  // namespace

double SolveLinearPart(const std::vector<double>& diffuse,
                       const std::vector<double>& specular,
                       const std::vector<double>& value,
                       const FixedParameters& fixed,
                       MaterialVector* params,
                       bool colored_specular) {
  const Moments mo = WithSpecular(
      DiffuseMoments(diffuse, value), diffuse, value, [&](size_t i) { return specular[i]; });
  return SolveFromMoments(mo, fixed, colored_specular, params);
}

namespace {

// The per-pixel factors of the scan. Each model's specular term factorizes
// into a part of eta only (Model::ScanFresnel) and a part of m only
// (ScanLobe); its diffuse term depends on eta at most (ScanDiffuse). So
// tabulating the parts per eta and per m makes each (m, eta) cell a product
// per pixel. The factors are the model's Basis terms, with its guards.
using fit_internal::ScanTables;

ScanTables Tabulate(const std::vector<PixelSamples>& scanned) {
  ScanTables t;
  for (const auto& s : scanned) {
    for (size_t i = 0; i < s.size(); ++i) {
      if (s.censored[i]) continue;  // a lower bound, not a value: no place in a least-squares start
      t.cosines.push_back({s.n_dot_l[i], s.nz[i], s.n_dot_h[i], s.v_dot_h});
      for (int ch = 0; ch < 3; ++ch) t.value.push_back(s.value[3 * i + ch]);
    }
  }
  return t;
}

// The squared error of the best linear part at each (m, eta) cell.
template <typename Model>
class CellSolver {
 public:
  CellSolver(const ScanTables& t,
             const std::vector<double>& etas,
             const FixedParameters& fixed,
             FresnelAngle angle,
             bool colored_specular,
             const std::vector<double>& ms,
             fit_internal::ScanLobeTable* kept)
      : t_(t),
        etas_(etas),
        fixed_(fixed),
        colored_(colored_specular),
        lobe_of_m_(t.size()),
        fresnel_table_(etas.size(), std::vector<double>(t.size())) {
    // F and the diffuse term per pixel for each eta of the grid, computed once.
    std::vector<double> diffuse(t.size());
    for (size_t j = 0; j < etas.size(); ++j) {
      for (size_t i = 0; i < t.size(); ++i) {
        fresnel_table_[j][i] = Model::ScanFresnel(t.cosines[i], etas[j], angle);
        diffuse[i] = Model::ScanDiffuse(t.cosines[i], etas[j], angle);
      }
      diffuse_moments_.push_back(DiffuseMoments(diffuse, t.value));
      diffuse_tables_.push_back(diffuse);
    }
    // The lobe per pixel for each m of the grid: kept from an earlier scan
    // of these pixels, or computed (the same values either way).
    constexpr fit_internal::ScanLobeTable::Lobe kLobe = &Model::ScanLobe;
    if (!kept->Matches(kLobe, t, ms)) {
      kept->lobe = kLobe;
      kept->cosines = t.cosines;
      kept->ms = ms;
      kept->chunks.clear();
      for (size_t start = 0; start < t.size(); start += kChunk) {
        const int c = int(std::min<size_t>(kChunk, t.size() - start));
        Eigen::MatrixXd& lobe = kept->chunks.emplace_back(kChunk, ms.size());
        for (size_t a = 0; a < ms.size(); ++a)
          for (int i = 0; i < c; ++i)
            lobe(i, a) = Model::ScanLobe(t.cosines[start + size_t(i)], ms[a]);
      }
    }
    lobe_table_ = &kept->chunks;
  }
  // Tabulates the specular term's factor of m for the cells that follow.
  void SetRoughness(double m) {
    m_ = m;
    for (size_t i = 0; i < t_.size(); ++i) lobe_of_m_[i] = Model::ScanLobe(t_.cosines[i], m);
  }
  // SetRoughness(ms[a]) for the grid's m_a, from the lobe table.
  void SetGridRoughness(const std::vector<double>& ms, size_t a) {
    m_ = ms[a];
    for (size_t i = 0; i < t_.size(); ++i)
      lobe_of_m_[i] = (*lobe_table_)[i / kChunk](Eigen::Index(i % kChunk), Eigen::Index(a));
  }
  // The cell (m, etas[j]): its squared error, its material in *params.
  double Cell(size_t j, MaterialVector* params) {
    (*params)[kParamM] = m_;
    (*params)[kParamEta] = etas_[j];
    ++cells_;
    const std::vector<double>& f = fresnel_table_[j];
    const Moments mo =
        WithSpecular(diffuse_moments_[j], diffuse_tables_[j], t_.value, [&](size_t i) {
          return f[i] * lobe_of_m_[i];
        });
    return SolveFromMoments(mo, fixed_, colored_, params);
  }
  // The squared error of every cell of the grid ms x etas, [m][eta]. The
  // specular moments of cell (a, j) are sums over the pixels of a lobe
  // value of m_a times an eta-j value (f, f d, f v_c; f^2 against the
  // lobe's square): all cells at once as two matrix products, accumulated
  // over chunks of pixels that stay in cache. The same sums as Cell's, added
  // in another order.
  std::vector<std::vector<double>> GridErrors(const std::vector<double>& ms) {
    const int num_m = int(ms.size()), num_eta = int(etas_.size());
    constexpr int kPerEta = 5;  // f, f d, f v_r, f v_g, f v_b
    Eigen::MatrixXd first = Eigen::MatrixXd::Zero(num_m, kPerEta * num_eta);
    Eigen::MatrixXd second = Eigen::MatrixXd::Zero(num_m, num_eta);
    Eigen::MatrixXd lobe2(kChunk, num_m);
    Eigen::MatrixXd by_eta(kChunk, kPerEta * num_eta), by_eta2(kChunk, num_eta);
    for (size_t start = 0; start < t_.size(); start += kChunk) {
      const int c = int(std::min<size_t>(kChunk, t_.size() - start));
      const Eigen::MatrixXd& lobe = (*lobe_table_)[start / kChunk];
      for (int a = 0; a < num_m; ++a)
        for (int i = 0; i < c; ++i) lobe2(i, a) = lobe(i, a) * lobe(i, a);
      for (int j = 0; j < num_eta; ++j) {
        const std::vector<double>& f = fresnel_table_[size_t(j)];
        const std::vector<double>& d = diffuse_tables_[size_t(j)];
        for (int i = 0; i < c; ++i) {
          const size_t p = start + size_t(i);
          by_eta(i, kPerEta * j) = f[p];
          by_eta(i, kPerEta * j + 1) = f[p] * d[p];
          for (int ch = 0; ch < 3; ++ch)
            by_eta(i, kPerEta * j + 2 + ch) = f[p] * t_.value[3 * p + ch];
          by_eta2(i, j) = f[p] * f[p];
        }
      }
      first.noalias() += lobe.topRows(c).transpose() * by_eta.topRows(c);
      second.noalias() += lobe2.topRows(c).transpose() * by_eta2.topRows(c);
    }
    std::vector<std::vector<double>> sse(ms.size(), std::vector<double>(etas_.size()));
    MaterialVector scratch{};
    for (int a = 0; a < num_m; ++a) {
      for (int j = 0; j < num_eta; ++j) {
        Moments mo = diffuse_moments_[size_t(j)];
        mo.s = first(a, kPerEta * j);
        mo.sd = first(a, kPerEta * j + 1);
        for (int ch = 0; ch < 3; ++ch) mo.si[ch] = first(a, kPerEta * j + 2 + ch);
        mo.ss = second(a, j);
        sse[size_t(a)][size_t(j)] = SolveFromMoments(mo, fixed_, colored_, &scratch);
        ++cells_;
      }
    }
    return sse;
  }
  int cells() const { return cells_; }

 private:
  static constexpr int kChunk = fit_internal::kScanChunk;
  const ScanTables& t_;
  const std::vector<double>& etas_;
  const FixedParameters& fixed_;
  bool colored_;
  std::vector<Moments> diffuse_moments_;
  std::vector<std::vector<double>> diffuse_tables_;
  const std::vector<Eigen::MatrixXd>* lobe_table_ = nullptr;
  std::vector<double> lobe_of_m_;
  std::vector<std::vector<double>> fresnel_table_;
  double m_ = 0.0;
  int cells_ = 0;
};

// The profile over eta: for each eta the best m on the grid, refined by a
// parabola through its neighbours in log m (the m grid is too coarse for a
// sharp highlight, and a wrong m makes the wrong eta look best).
template <typename Solver>
std::vector<std::pair<double, MaterialVector>> EtaProfile(Solver* solver,
                                                          const std::vector<double>& ms,
                                                          size_t num_etas) {
  const std::vector<std::vector<double>> sse = solver->GridErrors(ms);
  std::vector<std::pair<double, MaterialVector>> profile(num_etas);
  for (size_t j = 0; j < num_etas; ++j) {
    profile[j].first = std::numeric_limits<double>::infinity();
    size_t best = 0;
    for (size_t a = 1; a < ms.size(); ++a)
      if (sse[a][j] < sse[best][j]) best = a;
    std::vector<double> m_candidates;
    if (best > 0 && best + 1 < ms.size()) {
      const double y0 = sse[best - 1][j], y1 = sse[best][j], y2 = sse[best + 1][j];
      const double curvature = y0 - 2 * y1 + y2;
      if (curvature > 0) {
        const double offset = 0.5 * (y0 - y2) / curvature;  // in grid steps, |offset| <= 0.5
        m_candidates.push_back(ms[best] * std::pow(ms[best + 1] / ms[best], offset));
      }
    }
    // The grid's m first, then the refined one.
    for (size_t k = 0; k <= m_candidates.size(); ++k) {
      if (k == 0)
        solver->SetGridRoughness(ms, best);
      else
        solver->SetRoughness(m_candidates[k - 1]);
      MaterialVector params{};
      const double e = solver->Cell(j, &params);
      if (e < profile[j].first) profile[j] = {e, params};
    }
  }
  return profile;
}

// The scan for one model: its roughness grid log-spaced (ratio about 1.08-1.12)
// over the range real materials take within its domain; eta from nearly
// index-matched to metal-like.
template <typename Model>
std::vector<double> RoughnessGrid() {
  const double lowest = std::max(0.01, Model::Parameter(kParamM).lower);
  const double highest = std::min(1.5, Model::Parameter(kParamM).upper);
  std::vector<double> m_grid;
  for (int j = 0; j < 45; ++j) m_grid.push_back(lowest * std::pow(highest / lowest, j / 44.0));
  return m_grid;
}

template <typename Model>
GridScanResult ScanModel(const ScanTables& tables,
                         const FixedParameters& fixed,
                         FresnelAngle angle,
                         bool colored_specular,
                         fit_internal::ScanLobeTable* kept) {
  const std::vector<double> ms = Grid(fixed[kParamM], RoughnessGrid<Model>());
  const std::vector<double> etas =
      Grid(fixed[kParamEta],
           {1.05, 1.15, 1.3, 1.45, 1.6, 1.8, 2.0, 2.4, 3.0, 4.0, 5.5, 8.0, 12.0, 20.0, 40.0});

  GridScanResult result;
  result.pixels = tables.size();
  CellSolver<Model> solver(tables, etas, fixed, angle, colored_specular, ms, kept);
  const std::vector<std::pair<double, MaterialVector>> profile =
      EtaProfile(&solver, ms, etas.size());
  result.cells = solver.cells();
  // The profile over eta can have more than one basin (a broad highlight can
  // be matched by a moderate or by a metal-like eta): keep each local minimum
  // as a candidate start, best first.
  for (size_t j = 0; j < etas.size(); ++j) {
    const bool left = j == 0 || profile[j].first <= profile[j - 1].first;
    const bool right = j + 1 == etas.size() || profile[j].first <= profile[j + 1].first;
    if (left && right) result.candidates.push_back(profile[j]);
  }
  std::sort(result.candidates.begin(), result.candidates.end(), [](const auto& a, const auto& b) {
    return a.first < b.first;
  });
  result.sse = result.candidates.front().first;
  result.start = result.candidates.front().second;
  return result;
}

}  // namespace

GridScanResult InitializeByGridScan(const std::vector<PixelSamples>& samples,
                                    const FixedParameters& fixed,
                                    FresnelAngle angle,
                                    bool colored_specular,
                                    ModelKind model) {
  size_t total = 0;
  for (const auto& s : samples) total += s.size();
  if (total == 0) throw std::invalid_argument("no usable pixels to fit");
  fit_internal::ScanLobeTable table;
  return fit_internal::GridScan(
      Subsample(samples, fit_internal::kScanPixels), fixed, angle, colored_specular, model, &table);
}

namespace fit_internal {

GridScanResult GridScan(const std::vector<PixelSamples>& scanned,
                        const FixedParameters& fixed,
                        FresnelAngle angle,
                        bool colored_specular,
                        ModelKind model,
                        ScanLobeTable* kept) {
  size_t total = 0;
  for (const auto& s : scanned) total += s.size();
  if (total == 0) throw std::invalid_argument("no usable pixels to fit");
  const ScanTables tables = Tabulate(scanned);
  if (tables.size() == 0) throw std::invalid_argument("every usable pixel is saturated");
  if (model == ModelKind::kCookTorrance2) {
    // One lobe first, for eta's basins; then both lobes at each basin's eta.
    GridScanResult result = ScanModel<CookTorranceModel>(tables, fixed, angle, false, kept);
    constexpr size_t kMaxBasins = 3;
    result.candidates.resize(std::min(kMaxBasins, result.candidates.size()));
    result.candidates = fit_internal::ScanSecondLobe(tables,
                                                     fixed,
                                                     angle,
                                                     RoughnessGrid<CookTorrance2Model>(),
                                                     result.candidates,
                                                     &result.cells);
    result.sse = result.candidates.front().first;
    result.start = result.candidates.front().second;
    return result;
  }
  return VisitModel(model, [&](auto m) {
    return ScanModel<decltype(m)>(tables, fixed, angle, colored_specular, kept);
  });
}

}  // namespace fit_internal

}  // namespace ctfit
