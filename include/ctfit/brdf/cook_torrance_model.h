#pragma once
// The lecture's Cook-Torrance model (cook_torrance.h) as a model ctfit renders
// and fits (model.h): its parameter slots, their names and domains, and its
// pixel value as offset + weights x basis terms,
//   I_c = ambient_c + kd_c max(n.l, 0) + ks_c S(m, eta),
// with S = F D G / (n.v) at the Fresnel cosine the settings choose. m and eta
// are the nonlinear slots; ambient, kd and ks the linear weights.

#include <array>
#include <limits>

#include "ctfit/brdf/cook_torrance.h"
#include "ctfit/brdf/model.h"

namespace ctfit {

// Offsets into the parameter vector.
enum MaterialParameter : int {
  kParamM = 0,  // RMS slope m, unitless
  kParamEta,    // relative refractive index eta
  kParamKs,     // specular weight ks, red (or the one scalar for all channels)
  kParamKdR,    // diffuse weight kd, red; green and blue follow
  kParamKdG,
  kParamKdB,
  kParamAmbientR,  // ambient term, red; green and blue follow
  kParamAmbientG,
  kParamAmbientB,
  // ks, green and blue, for per-channel ks (--colored-specular). Last, so the
  // first kNumScalarKsVariables slots are the whole problem with scalar ks
  // (the default), whose ks_g and ks_b are copies of ks_r (parameterization.h).
  kParamKsG,
  kParamKsB,
  // The second lobe of cook-torrance-2 (cook_torrance_2_model.h): its RMS
  // slope and its weight. Last, so the first kNumScalarKsVariables or
  // kNumSingleLobeSlots slots are the whole problem of a one-lobe model, which
  // leaves these unused.
  kParamM2,
  kParamKs2,
  kNumMaterialParameters,
};
inline constexpr int kNumScalarKsVariables = kParamKsG;
inline constexpr int kNumSingleLobeSlots = kParamM2;

// The entry Parameter(slot) gives a slot its model does not use.
inline constexpr ParameterInfo kUnusedSlot = {"", 0.0, 0.0};

// The slot of channel c's ks (0 red, 1 green, 2 blue).
inline constexpr int KsParameter(int channel) {
  return channel == 0 ? kParamKs : kParamKsG + channel - 1;
}

// The domains the fitter keeps m and eta in (docs/material-json.md); the
// weights are >= 0 and unbounded above.
inline constexpr double kMinRoughness = 0.005;
inline constexpr double kMaxRoughness = 2.0;
inline constexpr double kMinEta = 1.01;
inline constexpr double kMaxEta = 100.0;

struct CookTorranceModel {
  static constexpr const char* kName = "cook-torrance";
  static constexpr int kNumParameters = kNumSingleLobeSlots;

  // The names the JSON and --fix use. With scalar ks the three ks slots are
  // one parameter, "ks" (the ks_r slot).
  static constexpr ParameterInfo Parameter(int slot) {
    constexpr double kInf = std::numeric_limits<double>::infinity();
    constexpr ParameterInfo kSlots[kNumSingleLobeSlots] = {
        {"m", kMinRoughness, kMaxRoughness},
        {"eta", kMinEta, kMaxEta},
        {"ks_r", 0.0, kInf},
        {"kd_r", 0.0, kInf},
        {"kd_g", 0.0, kInf},
        {"kd_b", 0.0, kInf},
        {"ambient_r", 0.0, kInf},
        {"ambient_g", 0.0, kInf},
        {"ambient_b", 0.0, kInf},
        {"ks_g", 0.0, kInf},
        {"ks_b", 0.0, kInf},
    };
    return slot < kNumParameters ? kSlots[slot] : kUnusedSlot;
  }

  // Which cosine the Fresnel term takes (cook_torrance.h).
  using Settings = FresnelAngle;

  // The basis: the Lambert cosine and the specular factor S.
  static constexpr int kNumBasis = 2;
  static constexpr int kDiffuseTerm = 0;
  static constexpr int kSpecularTerm = 1;

  template <typename T>
  static std::array<T, kNumBasis> Basis(const ShadingCosines<T>& c, const T* p, Settings angle) {
    return {DiffuseCosine(c), CookTorranceS(c, p[kParamM], p[kParamEta], angle)};
  }
  static constexpr int OffsetSlot(int channel) { return kParamAmbientR + channel; }
  // per_channel: ks per channel (--colored-specular); else ks_r serves all.
  static constexpr int BasisSlot(int term, int channel, bool per_channel) {
    return term == kDiffuseTerm ? kParamKdR + channel
                                : (per_channel ? KsParameter(channel) : kParamKs);
  }
  // Only S depends on the nonlinear slots (m, eta).
  static constexpr bool DependsOnNonlinear(int term) { return term == kSpecularTerm; }
  // The nonlinear slots, which the fast residual differentiates.
  static constexpr int kNumNonlinear = 2;
  static constexpr int NonlinearSlot(int j) { return j == 0 ? kParamM : kParamEta; }
  // The specular terms: what a ks slot weights, the light's intensity scales
  // (ks Is S) and the amplitude parameterization divides by F(c_ref).
  static constexpr bool IsSpecularTerm(int term) { return term == kSpecularTerm; }
  // max(n.l, 0) is linear in n where n.l > 0; S is not.
  static constexpr bool LinearInNormal(int term) { return term == kDiffuseTerm; }

  // The exact dielectric Fresnel at cosine c (the parameterization's
  // reference amplitude, parameterization.h).
  template <typename T>
  static T Fresnel(const T& cosine, const T& eta) {
    return FresnelDielectric(cosine, eta);
  }

  // The factors of the start's grid scan (fit/initialize.cc): the diffuse
  // term, and S as F(eta) times a factor of m, D G / (n.v) - CookTorranceS's
  // terms under its guards.
  static double ScanDiffuse(const ShadingCosines<double>& c, double, Settings) {
    return DiffuseCosine(c);
  }
  static double ScanFresnel(const ShadingCosines<double>& c, double eta, Settings angle) {
    return FresnelDielectric(angle == FresnelAngle::kIncidence ? c.n_dot_l : c.v_dot_h, eta);
  }
  static double ScanLobe(const ShadingCosines<double>& c, double m) {
    const bool lit = c.n_dot_l > 0 && c.n_dot_v > 0 && c.n_dot_h > 0;
    return lit ? BeckmannD(c.n_dot_h, m) *
                     (BlinnG(c.n_dot_h, c.n_dot_l, c.n_dot_v, c.v_dot_h) / c.n_dot_v)
               : 0.0;
  }
};

}  // namespace ctfit
