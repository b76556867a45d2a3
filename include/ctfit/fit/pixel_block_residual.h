#pragma once
// Residuals of a block of pixels against the Cook-Torrance model, for Ceres.
//
// Model (brdf/cook_torrance.h): for pixel i and channel c
//   r_ic = ambient_c + kd_c max(n.l, 0) + ks_c S(m, eta) - I_ic
// with I the pixel value divided by the light's intensity (so Is = 1), S and
// max(n.l, 0) averaged over the pixel's footprint where it has one; for a
// saturated pixel only r_ic = min(r_ic, 0) (pixel_samples.h); then the robust
// loss's transform (robust_loss.h).
// One residual block evaluates a few hundred pixels: a block per pixel would
// spend most of the time in Ceres' per-block bookkeeping.
//
// Parameter blocks: the optimiser's variables, laid out as MaterialParameter
// and mapped to the material by a Parameterization (parameterization.h); and,
// when the light is fitted (--fit-light), the observation's light direction,
// a 3-vector kept on the unit sphere by ceres::SphereManifold. Without it the
// cosines that depend only on the pixel and the given light are read from
// PixelSamples; with it they are computed from the normals every evaluation.

#include <ceres/ceres.h>

#include "ctfit/brdf/cook_torrance.h"
#include "ctfit/fit/parameterization.h"
#include "ctfit/fit/pixel_samples.h"
#include "ctfit/fit/robust_loss.h"
#include "ctfit/material/material.h"

namespace ctfit {

class PixelBlockResidual {
 public:
  PixelBlockResidual(const PixelSamples* samples,
                     size_t begin,
                     size_t end,
                     FresnelAngle angle,
                     const Parameterization& parameterization,
                     const RobustLoss& loss = {})
      : samples_(samples),
        begin_(begin),
        end_(end),
        angle_(angle),
        parameterization_(parameterization),
        loss_(loss) {}

  // The light given: cosines precomputed.
  template <typename T>
  bool operator()(const T* const variables, T* residuals) const {
    return Evaluate(variables, static_cast<const T*>(nullptr), residuals);
  }

  // The light fitted: `light` is its direction (unit length on the manifold;
  // normalized again here so a step off it cannot scale the shading).
  template <typename T>
  bool operator()(const T* const variables, const T* const light, T* residuals) const {
    return Evaluate(variables, light, residuals);
  }

  int num_residuals() const { return int(3 * (end_ - begin_)); }

  // The only place that spells the block sizes. With fit_light the cost
  // function takes a second parameter block, the light direction.
  static ceres::CostFunction* Create(const PixelSamples* samples,
                                     size_t begin,
                                     size_t end,
                                     FresnelAngle angle,
                                     const Parameterization& parameterization,
                                     const RobustLoss& loss = {},
                                     bool fit_light = false) {
    auto* functor = new PixelBlockResidual(samples, begin, end, angle, parameterization, loss);
    // The material block: kNumScalarKsVariables slots with scalar ks, all
    // kNumMaterialParameters with ks per channel (parameterization.h).
    constexpr int kScalar = kNumScalarKsVariables, kColored = kNumMaterialParameters;
    const bool colored = parameterization.colored_specular();
    const int rows = functor->num_residuals();
    using ceres::AutoDiffCostFunction;
    using ceres::DYNAMIC;
    if (fit_light) {
      if (colored)
        return new AutoDiffCostFunction<PixelBlockResidual, DYNAMIC, kColored, 3>(functor, rows);
      return new AutoDiffCostFunction<PixelBlockResidual, DYNAMIC, kScalar, 3>(functor, rows);
    }
    if (colored)
      return new AutoDiffCostFunction<PixelBlockResidual, DYNAMIC, kColored>(functor, rows);
    return new AutoDiffCostFunction<PixelBlockResidual, DYNAMIC, kScalar>(functor, rows);
  }

 private:
  // light: nullptr for the precomputed cosines of the given light, else the
  // fitted light's direction. False (a rejected step) where the light has no
  // length or points straight away from the camera (no half vector).
  template <typename T>
  bool Evaluate(const T* const variables, const T* const light, T* residuals) const {
    using std::sqrt;
    const PixelSamples& s = *samples_;
    T l[3] = {T(0.0), T(0.0), T(1.0)}, h[3] = {T(0.0), T(0.0), T(1.0)};
    T v_dot_h(s.v_dot_h);
    if (light) {
      const T norm = sqrt(light[0] * light[0] + light[1] * light[1] + light[2] * light[2]);
      if (!(norm > T(1e-12))) return false;
      for (int a = 0; a < 3; ++a) l[a] = light[a] / norm;
      // h = normalize(l + v), v = +z (orthographic camera).
      const T hz = l[2] + T(1.0);
      const T h_norm2 = l[0] * l[0] + l[1] * l[1] + hz * hz;
      if (!(h_norm2 > T(kMinHalfVectorNorm2))) return false;
      const T h_norm = sqrt(h_norm2);
      h[0] = l[0] / h_norm;
      h[1] = l[1] / h_norm;
      h[2] = hz / h_norm;
      v_dot_h = h[2];
    }
    T material[kNumMaterialParameters];
    parameterization_.ToMaterial(variables, material);
    const T& m = material[kParamM];
    const T& eta = material[kParamEta];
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
          const ShadingCosines<T> c =
              light
                  ? ShadingCosines<T>{s.sub_nx[j] * l[0] + s.sub_ny[j] * l[1] + s.sub_nz[j] * l[2],
                                      T(s.sub_nz[j]),
                                      s.sub_nx[j] * h[0] + s.sub_ny[j] * h[1] + s.sub_nz[j] * h[2],
                                      v_dot_h}
                  : ShadingCosines<T>{
                        T(s.sub_n_dot_l[j]), T(s.sub_nz[j]), T(s.sub_n_dot_h[j]), v_dot_h};
          specular += CookTorranceS(c, m, eta, angle_);
          diffuse += DiffuseCosine(c);
        }
        const T inverse_count(1.0 / double(last - first));
        specular *= inverse_count;
        diffuse *= inverse_count;
      } else {
        const ShadingCosines<T> c =
            light ? ShadingCosines<T>{s.nx[i] * l[0] + s.ny[i] * l[1] + s.nz[i] * l[2],
                                      T(s.nz[i]),
                                      s.nx[i] * h[0] + s.ny[i] * h[1] + s.nz[i] * h[2],
                                      v_dot_h}
                  : ShadingCosines<T>{T(s.n_dot_l[i]), T(s.nz[i]), T(s.n_dot_h[i]), v_dot_h};
        specular = CookTorranceS(c, m, eta, angle_);
        diffuse = DiffuseCosine(c);
        // An aggregated block under a fitted light: its members' mean n.l
        // (pixel_samples.h); given lights store that in n_dot_l already.
        if (light && !s.mean_normal_length.empty()) diffuse *= T(double(s.mean_normal_length[i]));
      }
      const double scale = s.weight.empty() ? 1.0 : std::sqrt(double(s.weight[i]));
      for (int c = 0; c < 3; ++c) {
        // ks per channel: ks_r, ks_g, ks_b (copies of ks_r for scalar ks).
        T residual = CookTorranceChannel(diffuse,
                                         specular,
                                         material[KsParameter(c)],
                                         material[kParamKdR + c],
                                         material[kParamAmbientR + c],
                                         one) -
                     T(s.value[3 * i + c]);
        // A saturated pixel only says the truth is not darker than its value:
        // a prediction above it costs nothing (a one-sided, censored residual).
        using std::fmin;
        if (s.censored[i]) residual = fmin(residual, T(0.0));
        *r++ = (loss_.kind == LossKind::kNone ? residual : loss_.Apply(residual)) * scale;
      }
    }
    return true;
  }

  const PixelSamples* samples_;
  size_t begin_;
  size_t end_;
  FresnelAngle angle_;
  Parameterization parameterization_;
  RobustLoss loss_;
};

}  // namespace ctfit
