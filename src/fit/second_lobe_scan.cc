// cook-torrance-2's start (scan_internal.h): at each eta basin of the one-lobe
// scan, every pair of the roughness grid with both lobes' weights solved.
//
// With eta fixed the model is linear in (ks1, ks2, kd, ambient) for each
// (m1, m2), and every sum its normal equations need is a sum over one lobe's
// factor S(m) = F D(m) G / (n.v), except the cross term sum S(m1) S(m2). So
// the sums of each m are tabulated once and a pair costs one dot product.
#include <Eigen/Dense>

#include "scan_internal.h"

namespace ctfit::fit_internal {
namespace {

// Linear unknowns: ks1, ks2, kd (r, g, b), ambient (r, g, b).
constexpr int kUnknowns = 8;
constexpr int kKs1 = 0, kKs2 = 1, kKd = 2, kAmbient = 5;
using Matrix8 = Eigen::Matrix<double, kUnknowns, kUnknowns>;
using Vector8 = Eigen::Matrix<double, kUnknowns, 1>;

// The sums of one lobe's factor s_i = S(m) over the pixels.
struct LobeSums {
  std::vector<double> s;                  // per pixel
  double ss = 0, sd = 0, s1 = 0, si = 0;  // s^2, s d, s, s (I_r + I_g + I_b)
};

struct DiffuseSums {
  double n = 0, dd = 0, d = 0, ii = 0;
  double di[3] = {0, 0, 0}, i[3] = {0, 0, 0};
};

std::optional<double> Held(const FixedParameters& fixed, int slot) { return fixed[size_t(slot)]; }

// The sums of the diffuse factor and the values, the same for every cell;
// also each pixel's diffuse factor and its channels' sum.
DiffuseSums SumDiffuse(const ScanTables& t,
                       FresnelAngle angle,
                       std::vector<double>* diffuse,
                       std::vector<double>* value_sum) {
  DiffuseSums ds;
  diffuse->assign(t.size(), 0.0);
  value_sum->assign(t.size(), 0.0);
  for (size_t i = 0; i < t.size(); ++i) {
    const double d = CookTorranceModel::ScanDiffuse(t.cosines[i], 0.0, angle);
    (*diffuse)[i] = d;
    ds.n += 1;
    ds.dd += d * d;
    ds.d += d;
    for (int c = 0; c < 3; ++c) {
      const double v = t.value[3 * i + c];
      (*value_sum)[i] += v;
      ds.di[c] += d * v;
      ds.i[c] += v;
      ds.ii += v * v;
    }
  }
  return ds;
}

// The sums of S = F x lobe over the pixels.
LobeSums SumLobe(const std::vector<double>& fresnel,
                 const std::vector<double>& lobe,
                 const std::vector<double>& diffuse,
                 const std::vector<double>& value_sum) {
  LobeSums l;
  l.s.resize(lobe.size());
  for (size_t i = 0; i < lobe.size(); ++i) {
    const double s = fresnel[i] * lobe[i];
    l.s[i] = s;
    l.ss += s * s;
    l.sd += s * diffuse[i];
    l.s1 += s;
    l.si += s * value_sum[i];
  }
  return l;
}

// The squared error of the best non-negative weights for the lobe pair
// (p, q), the weights in *x.
double SolvePair(const LobeSums& p,
                 const LobeSums& q,
                 const DiffuseSums& ds,
                 const std::array<std::optional<double>, kUnknowns>& held,
                 Vector8* x) {
  double cross = 0.0;
  for (size_t i = 0; i < p.s.size(); ++i) cross += p.s[i] * q.s[i];
  Matrix8 am = Matrix8::Zero();
  Vector8 bv = Vector8::Zero();
  am(kKs1, kKs1) = 3 * p.ss;
  am(kKs2, kKs2) = 3 * q.ss;
  am(kKs1, kKs2) = am(kKs2, kKs1) = 3 * cross;
  bv(kKs1) = p.si;
  bv(kKs2) = q.si;
  for (int c = 0; c < 3; ++c) {
    const int kd = kKd + c, ambient = kAmbient + c;
    am(kKs1, kd) = am(kd, kKs1) = p.sd;
    am(kKs2, kd) = am(kd, kKs2) = q.sd;
    am(kKs1, ambient) = am(ambient, kKs1) = p.s1;
    am(kKs2, ambient) = am(ambient, kKs2) = q.s1;
    am(kd, kd) = ds.dd;
    am(kd, ambient) = am(ambient, kd) = ds.d;
    am(ambient, ambient) = ds.n;
    bv(kd) = ds.di[c];
    bv(ambient) = ds.i[c];
  }
  return SolveNonNegative<kUnknowns>(am, bv, ds.ii, held, x);
}

// `base` with the pair's slopes and weights.
MaterialVector PairMaterial(MaterialVector base, double m1, double m2, const Vector8& x) {
  base[kParamM] = m1;
  base[kParamM2] = m2;
  base[kParamKs] = base[kParamKsG] = base[kParamKsB] = x(kKs1);
  base[kParamKs2] = x(kKs2);
  for (int c = 0; c < 3; ++c) {
    base[size_t(kParamKdR + c)] = x(kKd + c);
    base[size_t(kParamAmbientR + c)] = x(kAmbient + c);
  }
  return base;
}

}  // namespace

std::vector<std::pair<double, MaterialVector>> ScanSecondLobe(
    const ScanTables& t,
    const FixedParameters& fixed,
    FresnelAngle angle,
    const std::vector<double>& ms,
    const std::vector<std::pair<double, MaterialVector>>& one_lobe,
    int* cells) {
  const size_t n = t.size();
  std::vector<double> diffuse, value_sum;
  const DiffuseSums ds = SumDiffuse(t, angle, &diffuse, &value_sum);
  std::array<std::optional<double>, kUnknowns> held;
  held[kKs1] = Held(fixed, kParamKs);
  held[kKs2] = Held(fixed, kParamKs2);
  for (int c = 0; c < 3; ++c) {
    held[size_t(kKd + c)] = Held(fixed, kParamKdR + c);
    held[size_t(kAmbient + c)] = Held(fixed, kParamAmbientR + c);
  }
  const bool either_fixed = fixed[kParamM] || fixed[kParamM2];
  const std::vector<double> m1s = fixed[kParamM] ? std::vector<double>{*fixed[kParamM]} : ms;
  const std::vector<double> m2s = fixed[kParamM2] ? std::vector<double>{*fixed[kParamM2]} : ms;
  // The lobe factors of m (without F, which depends on eta only).
  const auto lobes_of = [&](const std::vector<double>& grid) {
    std::vector<std::vector<double>> lobes(grid.size(), std::vector<double>(n));
    for (size_t a = 0; a < grid.size(); ++a)
      for (size_t i = 0; i < n; ++i)
        lobes[a][i] = CookTorranceModel::ScanLobe(t.cosines[i], grid[a]);
    return lobes;
  };
  const bool same_grid = m1s == m2s;
  const std::vector<std::vector<double>> lobes1 = lobes_of(m1s);
  const std::vector<std::vector<double>> lobes2 = same_grid ? lobes1 : lobes_of(m2s);

  std::vector<std::pair<double, MaterialVector>> out;
  for (const auto& candidate : one_lobe) {
    const MaterialVector& one_material = candidate.second;
    std::vector<double> fresnel(n);
    for (size_t i = 0; i < n; ++i)
      fresnel[i] = CookTorranceModel::ScanFresnel(t.cosines[i], one_material[kParamEta], angle);
    std::vector<LobeSums> first, second;
    for (const auto& l : lobes1) first.push_back(SumLobe(fresnel, l, diffuse, value_sum));
    if (!same_grid)
      for (const auto& l : lobes2) second.push_back(SumLobe(fresnel, l, diffuse, value_sum));
    const std::vector<LobeSums>& seconds = same_grid ? first : second;
    std::pair<double, MaterialVector> best = {std::numeric_limits<double>::infinity(),
                                              one_material};
    for (size_t a = 0; a < m1s.size(); ++a) {
      for (size_t b = 0; b < m2s.size(); ++b) {
        // The core is the narrower lobe; a pair of equal slopes is one lobe.
        if (m1s[a] == m2s[b] || (!(m1s[a] < m2s[b]) && !either_fixed)) continue;
        Vector8 x;
        const double sse = SolvePair(first[a], seconds[b], ds, held, &x);
        ++*cells;
        if (sse < best.first) best = {sse, PairMaterial(one_material, m1s[a], m2s[b], x)};
      }
    }
    out.push_back(best);
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  return out;
}

}  // namespace ctfit::fit_internal
