#pragma once
// Residuals of a block of pixels against the Cook-Torrance model, for Ceres.
//
// Model (brdf/cook_torrance.h): for pixel i and channel c
//   r_ic = ambient_c + kd_c max(n.l, 0) + ks S(m, eta) - I_ic
// with I the pixel value divided by the light's intensity (so Is = 1), S and
// max(n.l, 0) averaged over the pixel's footprint where it has one; for a
// saturated pixel only r_ic = min(r_ic, 0) (pixel_samples.h).
// One residual block evaluates a few hundred pixels: a block per pixel would
// spend most of the time in Ceres' per-block bookkeeping.
//
// Parameter block: the optimiser's variables, laid out as MaterialParameter
// and mapped to the material by a Parameterisation (parameterisation.h).

#include <ceres/ceres.h>


#include "ctfit/brdf/cook_torrance.h"
#include "ctfit/fit/parameterisation.h"
#include "ctfit/fit/pixel_samples.h"
#include "ctfit/material/material.h"

namespace ctfit {

class PixelBlockResidual {
 public:
  PixelBlockResidual(const PixelSamples* samples,
                     size_t begin,
                     size_t end,
                     FresnelAngle angle,
                     const Parameterisation& parameterisation)
      : samples_(samples), begin_(begin), end_(end), angle_(angle), parameterisation_(parameterisation) {}

  template <typename T>
  bool operator()(const T* const variables, T* residuals) const {
    T material[kNumMaterialParameters];
    parameterisation_.ToMaterial(variables, material);
    const T& m = material[kParamM];
    const T& eta = material[kParamEta];
    const T& ks = material[kParamKs];
    const PixelSamples& s = *samples_;
    const T v_dot_h(s.v_dot_h);
    const T one(1.0);
    T* r = residuals;
    for (size_t i = begin_; i < end_; ++i) {
      T specular, diffuse;
      if (s.HasFootprint(i)) {
        // The pixel's mean over its footprint sub-samples (pixel_samples.h).
        specular = T(0.0);
        diffuse = T(0.0);
        const uint32_t first = s.footprint_begin[i], last = s.footprint_begin[i + 1];
        for (uint32_t j = first; j < last; ++j) {
          const ShadingCosines<T> sub{T(s.sub_n_dot_l[j]), T(s.sub_nz[j]), T(s.sub_n_dot_h[j]), v_dot_h};
          specular += CookTorranceS(sub, m, eta, angle_);
          diffuse += DiffuseCosine(sub);
        }
        const T inverse_count(1.0 / double(last - first));
        specular *= inverse_count;
        diffuse *= inverse_count;
      } else {
        const ShadingCosines<T> cosines{T(s.n_dot_l[i]), T(s.nz[i]), T(s.n_dot_h[i]), v_dot_h};
        specular = CookTorranceS(cosines, m, eta, angle_);
        diffuse = DiffuseCosine(cosines);
      }
      for (int c = 0; c < 3; ++c) {
        const T residual = CookTorranceChannel(diffuse,
                                               specular,
                                               ks,
                                               material[kParamKdR + c],
                                               material[kParamAmbientR + c],
                                               one) -
                           T(s.value[3 * i + c]);
        // A saturated pixel only says the truth is not darker than its value:
        // a prediction above it costs nothing (a one-sided, censored residual).
        using std::fmin;
        *r++ = s.censored[i] ? fmin(residual, T(0.0)) : residual;
      }
    }
    return true;
  }

  int num_residuals() const { return int(3 * (end_ - begin_)); }

  // The only place that spells the block sizes.
  static ceres::CostFunction* Create(const PixelSamples* samples,
                                     size_t begin,
                                     size_t end,
                                     FresnelAngle angle,
                                     const Parameterisation& parameterisation) {
    auto* functor = new PixelBlockResidual(samples, begin, end, angle, parameterisation);
    return new ceres::AutoDiffCostFunction<PixelBlockResidual, ceres::DYNAMIC, kNumMaterialParameters>(
        functor, functor->num_residuals());
  }

 private:
  const PixelSamples* samples_;
  size_t begin_;
  size_t end_;
  FresnelAngle angle_;
  Parameterisation parameterisation_;
};

}  // namespace ctfit
