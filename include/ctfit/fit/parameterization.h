#pragma once
// The variables the optimiser moves, and how they map to material parameters.
//
// Two slots of the material vector are reparameterized, because in the plain
// variables the least-squares landscape has a curved valley and a plateau
// that stalled Levenberg-Marquardt (measured on round trips, see the tests):
//   - eta slot: r = (eta - 1)/(eta + 1) = sqrt(F0), in (0, 1). As eta grows F
//     flattens and d/d(eta) vanishes (eta = 20 and eta = 100 look alike), so an
//     optimiser that overshoots to large eta stays there; in r the same range
//     is compressed into r in [0.9, 0.98] with a gradient that does not vanish.
//     eta = (1 + r)/(1 - r).
//   - ks slot: the specular amplitude A = ks F(c_ref, eta), with c_ref = v.h,
//     the Fresnel cosine at the highlight's peak (there n = h, so n.l = v.h
//     too). The data fix A directly; eta only shapes F over the sphere. In
//     (ks, eta) the optimiser crawls along the valley ks F = const.
//     With colored specular (--colored-specular) each channel's ks slot is
//     its channel's amplitude A_c = ks_c F(c_ref, eta); with a second lobe
//     (cook-torrance-2) its weight's slot is its amplitude ks2 F(c_ref, eta).
// A held (--fix) parameter keeps its own slot, unchanged, so it is held exactly.
// With scalar ks (the default) the ks_g and ks_b slots are not variables: the
// material's ks_g and ks_b are copies of ks_r (and the fit holds those slots).
// The variables are the first NumVariables() slots: 9 with scalar ks, 11 with
// ks per channel, all 13 for cook-torrance-2 (whose ks_g and ks_b slots are
// held copies).

#include <Eigen/Core>
#include <optional>

#include "ctfit/brdf/fresnel.h"
#include "ctfit/material/material.h"

namespace ctfit {

// The eta slot's variable r = (eta - 1)/(eta + 1) = sqrt(F0), in (0, 1).
inline double EtaToR(double eta) { return (eta - 1.0) / (eta + 1.0); }

class Parameterization {
 public:
  // reference_cosine: c_ref; reparameterize_eta / _ks: false where held (any
  // ks slot, for colored specular).
  // model: whose Fresnel the amplitude A = ks F(c_ref) takes, and whose
  // domains bound the slots.
  Parameterization(double reference_cosine,
                   bool reparameterize_eta,
                   bool reparameterize_ks,
                   bool colored_specular = false,
                   ModelKind model = ModelKind::kCookTorrance)
      : reference_cosine_(reference_cosine),
        eta_as_r_(reparameterize_eta),
        ks_as_amplitude_(reparameterize_ks),
        colored_specular_(colored_specular),
        model_(model) {}

  // Optimiser variables x -> material parameters p (any scalar type).
  template <typename T>
  void ToMaterial(const T* x, T* p) const {
    // With scalar ks, x has kNumScalarKsVariables entries only; the slots
    // past NumVariables() that are no copies are unused by the model.
    const int n = NumVariables();
    for (int i = 0; i < n; ++i) p[i] = x[i];
    for (int i = n; i < kNumMaterialParameters; ++i) p[i] = T(0.0);
    p[kParamEta] = EtaFromSlot(x[kParamEta]);
    const T scale = SpecularScale(p[kParamEta]);
    if (ks_as_amplitude_) {
      for (int c = 0; c < (colored_specular_ ? 3 : 1); ++c)
        p[KsParameter(c)] = x[KsParameter(c)] * scale;
      if (two_lobes()) p[kParamKs2] = x[kParamKs2] * scale;
    }
    if (!colored_specular_) p[kParamKsG] = p[kParamKsB] = p[kParamKs];
  }

  // eta from its slot's variable: (1 + r)/(1 - r), or the slot itself where
  // eta is held.
  template <typename T>
  T EtaFromSlot(const T& slot) const {
    return eta_as_r_ ? (T(1.0) + slot) / (T(1.0) - slot) : slot;
  }
  // ks_c / A_c = 1/F(c_ref, eta) where the ks slots carry the amplitude, else 1.
  template <typename T>
  T SpecularScale(const T& eta) const {
    return ks_as_amplitude_ ? T(1.0) / ReferenceFresnel(eta) : T(1.0);
  }
  // The model's F(c_ref, eta).
  template <typename T>
  T ReferenceFresnel(const T& eta) const {
    return ModelFresnel(model_, T(reference_cosine_), eta);
  }

  // The variable slot that carries channel c's specular weight.
  int KsSlot(int channel) const { return colored_specular_ ? KsParameter(channel) : kParamKs; }
  // The optimiser's variables: the first NumVariables() material slots (the
  // ks_g and ks_b slots only with per-channel ks).
  // The two sizes of the variable block, for the cost functions' templates.
  static constexpr int kScalarKsVariables = kNumScalarKsVariables;
  static constexpr int kPerChannelKsVariables = kNumSingleLobeSlots;
  static constexpr int kTwoLobeVariables = kNumMaterialParameters;
  int NumVariables() const {
    return two_lobes() ? kTwoLobeVariables
                       : (colored_specular_ ? kPerChannelKsVariables : kScalarKsVariables);
  }
  // Whether the model has the second lobe's slots (cook-torrance-2).
  bool two_lobes() const { return ModelUsesSlot(model_, kParamKs2); }

  MaterialVector ToMaterial(const MaterialVector& x) const;
  MaterialVector FromMaterial(const MaterialVector& p) const;
  // d p / d x at x, for carrying a covariance from x to p.
  Eigen::Matrix<double, kNumMaterialParameters, kNumMaterialParameters> Jacobian(
      const MaterialVector& x) const;
  double LowerBound(int i) const;
  double reference_cosine() const { return reference_cosine_; }
  bool eta_as_r() const { return eta_as_r_; }
  bool ks_as_amplitude() const { return ks_as_amplitude_; }
  bool colored_specular() const { return colored_specular_; }
  ModelKind model() const { return model_; }
  double UpperBound(int i) const;

 private:
  double reference_cosine_;
  bool eta_as_r_;
  bool ks_as_amplitude_;
  bool colored_specular_;
  ModelKind model_;
};

}  // namespace ctfit
