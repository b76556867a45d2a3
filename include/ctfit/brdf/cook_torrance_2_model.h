#pragma once
// Cook and Torrance's own form for a surface with two scales of roughness
// (Cook & Torrance 1982, "A Reflectance Model for Computer Graphics", ACM TOG
// 1(1), section 4.1: D = sum_j w_j D(m_j) with sum_j w_j = 1): a sharp core
// and a broad haze, each a Beckmann distribution (beckmann.h), sharing F, G
// and ks,
//   I_c = ambient_c + kd_c max(n.l, 0)
//         + ks Is F G / (n.v) [w1 D(m1) + w2 D(m2)],   w1 + w2 = 1.
// As a model ctfit fits (model.h) the mixture is written in its linear form:
// the ks slot holds the core's weight ks1 = ks w1 and the ks2 slot the haze's
// ks2 = ks w2, each weighting its own S(m_j) = F D(m_j) G / (n.v)
// (CookTorranceS). That keeps the offset + weights x basis form, so the start
// solves both weights in closed form, and the paper's parameters follow
// exactly: ks = ks1 + ks2, w2 = ks2 / ks. m1, m2 and eta are the nonlinear
// slots. The highlight is white (one scalar ks), as in the lecture's default.

#include <array>
#include <limits>

#include "ctfit/brdf/cook_torrance.h"
#include "ctfit/brdf/cook_torrance_model.h"
#include "ctfit/brdf/model.h"

namespace ctfit {

// S of the mixture per unit ks: F G / (n.v) [w1 D(m1) + w2 D(m2)], with
// w1 = 1 - w2 (Cook & Torrance 1982, section 4.1). The reference the model's
// linear form is tested against.
template <typename T>
T CookTorranceTwoSlopeS(const ShadingCosines<T>& c,
                        const T& m1,
                        const T& m2,
                        const T& w2,
                        const T& eta,
                        FresnelAngle angle) {
  return (T(1.0) - w2) * CookTorranceS(c, m1, eta, angle) + w2 * CookTorranceS(c, m2, eta, angle);
}

struct CookTorrance2Model {
  static constexpr const char* kName = "cook-torrance-2";
  static constexpr int kNumParameters = kNumMaterialParameters;

  // The names the JSON and --fix use: m1 and ks1 are the core's, m2 and ks2
  // the haze's; the other slots and every domain are Cook-Torrance's (ks_g
  // and ks_b are held equal to ks1: the highlight is white).
  static constexpr ParameterInfo Parameter(int slot) {
    constexpr double kInf = std::numeric_limits<double>::infinity();
    switch (slot) {
      case kParamM:
        return {"m1", kMinRoughness, kMaxRoughness};
      case kParamKs:
        return {"ks1", 0.0, kInf};
      case kParamKsG:
        return {"ks1_g", 0.0, kInf};
      case kParamKsB:
        return {"ks1_b", 0.0, kInf};
      case kParamM2:
        return {"m2", kMinRoughness, kMaxRoughness};
      case kParamKs2:
        return {"ks2", 0.0, kInf};
      default:
        return CookTorranceModel::Parameter(slot);
    }
  }

  using Settings = FresnelAngle;

  static constexpr int kNumBasis = 3;
  static constexpr int kDiffuseTerm = 0;
  static constexpr int kSpecularTerm = 1;  // the core's S(m1)
  static constexpr int kHazeTerm = 2;      // the haze's S(m2)

  // S(m_j) = [F G / (n.v)] D(m_j): the lobes share the bracket, computed once.
  template <typename T>
  static std::array<T, kNumBasis> Basis(const ShadingCosines<T>& c, const T* p, Settings angle) {
    const T fg = CookTorranceFresnelGeometry(c, p[kParamEta], angle);
    if (!(fg > T(0.0))) return {DiffuseCosine(c), T(0.0), T(0.0)};
    return {DiffuseCosine(c),
            fg * BeckmannD(c.n_dot_h, p[kParamM]),
            fg * BeckmannD(c.n_dot_h, p[kParamM2])};
  }
  static constexpr int OffsetSlot(int channel) { return kParamAmbientR + channel; }
  // One scalar weight per lobe, for every channel.
  static constexpr int BasisSlot(int term, int channel, bool) {
    return term == kDiffuseTerm ? kParamKdR + channel : (term == kHazeTerm ? kParamKs2 : kParamKs);
  }
  static constexpr bool DependsOnNonlinear(int term) { return term != kDiffuseTerm; }
  static constexpr int kNumNonlinear = 3;
  static constexpr int NonlinearSlot(int j) {
    return j == 0 ? kParamM : (j == 1 ? kParamEta : kParamM2);
  }
  static constexpr bool IsSpecularTerm(int term) { return term != kDiffuseTerm; }
  static constexpr bool LinearInNormal(int term) { return term == kDiffuseTerm; }

  template <typename T>
  static T Fresnel(const T& cosine, const T& eta) {
    return FresnelDielectric(cosine, eta);
  }

  // The one-lobe factors, for the first stage of the start (fit/initialize.cc
  // scans one lobe, then the haze's m2 with both weights solved).
  static double ScanDiffuse(const ShadingCosines<double>& c, double eta, Settings angle) {
    return CookTorranceModel::ScanDiffuse(c, eta, angle);
  }
  static double ScanFresnel(const ShadingCosines<double>& c, double eta, Settings angle) {
    return CookTorranceModel::ScanFresnel(c, eta, angle);
  }
  static double ScanLobe(const ShadingCosines<double>& c, double m) {
    return CookTorranceModel::ScanLobe(c, m);
  }
};

}  // namespace ctfit
