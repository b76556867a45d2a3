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

}  // namespace

std::vector<std::pair<double, MaterialVector>> ScanSecondLobe(
    const ScanTables& t,
    const FixedParameters& fixed,
    FresnelAngle angle,
    const std::vector<double>& ms,
    const std::vector<std::pair<double, MaterialVector>>& one_lobe,
    int* cells) {
  const size_t n = t.size();
  std::vector<double> diffuse(n), value_sum(n);
  DiffuseSums ds;
  for (size_t i = 0; i < n; ++i) {
    const double d = CookTorranceModel::ScanDiffuse(t.cosines[i], 0.0, angle);
    diffuse[i] = d;
    ds.n += 1;
    ds.dd += d * d;
    ds.d += d;
    for (int c = 0; c < 3; ++c) {
      const double v = t.value[3 * i + c];
      value_sum[i] += v;
      ds.di[c] += d * v;
      ds.i[c] += v;
      ds.ii += v * v;
    }
  }
  std::array<std::optional<double>, kUnknowns> held;
  held[kKs1] = Held(fixed, kParamKs);
  held[kKs2] = Held(fixed, kParamKs2);
  for (int c = 0; c < 3; ++c) {
    held[size_t(kKd + c)] = Held(fixed, kParamKdR + c);
    held[size_t(kAmbient + c)] = Held(fixed, kParamAmbientR + c);
  }
  const std::vector<double> m1s = fixed[kParamM] ? std::vector<double>{*fixed[kParamM]} : ms;
  const std::vector<double> m2s = fixed[kParamM2] ? std::vector<double>{*fixed[kParamM2]} : ms;
  // The lobe factors of m (without F, which depends on eta only).
  const auto lobe_of = [&](double m) {
    std::vector<double> l(n);
    for (size_t i = 0; i < n; ++i) l[i] = CookTorranceModel::ScanLobe(t.cosines[i], m);
    return l;
  };
  const bool same_grid = m1s == m2s;
  std::vector<std::vector<double>> lobes1, lobes2;
  for (double m : m1s) lobes1.push_back(lobe_of(m));
  if (!same_grid)
    for (double m : m2s) lobes2.push_back(lobe_of(m));

  std::vector<std::pair<double, MaterialVector>> out;
  for (const auto& [one_sse, one_material] : one_lobe) {
    const double eta = one_material[kParamEta];
    std::vector<double> fresnel(n);
    for (size_t i = 0; i < n; ++i)
      fresnel[i] = CookTorranceModel::ScanFresnel(t.cosines[i], eta, angle);
    const auto sums = [&](const std::vector<double>& lobe) {
      LobeSums l;
      l.s.resize(n);
      for (size_t i = 0; i < n; ++i) {
        const double s = fresnel[i] * lobe[i];
        l.s[i] = s;
        l.ss += s * s;
        l.sd += s * diffuse[i];
        l.s1 += s;
        l.si += s * value_sum[i];
      }
      return l;
    };
    std::vector<LobeSums> first, distinct_second;
    for (const auto& l : lobes1) first.push_back(sums(l));
    for (const auto& l : lobes2) distinct_second.push_back(sums(l));
    const std::vector<LobeSums>& second = same_grid ? first : distinct_second;

    double best = std::numeric_limits<double>::infinity();
    MaterialVector best_material = one_material;
    for (size_t a = 0; a < m1s.size(); ++a) {
      for (size_t b = 0; b < m2s.size(); ++b) {
        // The core is the narrower lobe; a pair of equal slopes is one lobe.
        if (!(m1s[a] < m2s[b]) && !(fixed[kParamM] || fixed[kParamM2])) continue;
        if (m1s[a] == m2s[b]) continue;
        const LobeSums& p = first[a];
        const LobeSums& q = second[b];
        double cross = 0.0;
        for (size_t i = 0; i < n; ++i) cross += p.s[i] * q.s[i];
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
        Vector8 x;
        const double sse = SolveNonNegative<kUnknowns>(am, bv, ds.ii, held, &x);
        ++*cells;
        if (!(sse < best)) continue;
        best = sse;
        best_material = one_material;
        best_material[kParamM] = m1s[a];
        best_material[kParamM2] = m2s[b];
        best_material[kParamKs] = best_material[kParamKsG] = best_material[kParamKsB] = x(kKs1);
        best_material[kParamKs2] = x(kKs2);
        for (int c = 0; c < 3; ++c) {
          best_material[size_t(kParamKdR + c)] = x(kKd + c);
          best_material[size_t(kParamAmbientR + c)] = x(kAmbient + c);
        }
      }
    }
    out.push_back({best, best_material});
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  return out;
}

}  // namespace ctfit::fit_internal
