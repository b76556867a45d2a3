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

#include "ctfit/brdf/cook_torrance_model.h"
#include "ctfit/fit/parameterization.h"
#include "ctfit/fit/pixel_samples.h"
#include "ctfit/fit/pixel_terms.h"
#include "ctfit/fit/robust_loss.h"
#include "ctfit/material/material.h"

namespace ctfit {

// Model: a reflectance model (brdf/model.h) whose slots the Parameterization
// maps to.
template <typename Model>
class PixelBlockResidualT {
 public:
  explicit PixelBlockResidualT(const PixelBlockSpan<Model>& span) : span_(span) {}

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

  int num_residuals() const { return span_.num_residuals(); }

  // The only place that spells the block sizes. With fit_light the cost
  // function takes a second parameter block, the light direction.
  static ceres::CostFunction* Create(const PixelBlockSpan<Model>& span, bool fit_light = false) {
    auto* functor = new PixelBlockResidualT(span);
    // The material block: kScalarKsVariables slots with scalar ks,
    // kPerChannelKsVariables with ks per channel, kTwoLobeVariables with a
    // second lobe (parameterization.h).
    constexpr int kScalar = Parameterization::kScalarKsVariables;
    constexpr int kColored = Parameterization::kPerChannelKsVariables;
    constexpr int kTwoLobe = Parameterization::kTwoLobeVariables;
    const int variables = span.parameterization.NumVariables();
    const int rows = functor->num_residuals();
    using ceres::AutoDiffCostFunction;
    using ceres::DYNAMIC;
    if (fit_light) {
      if (variables == kTwoLobe)
        return new AutoDiffCostFunction<PixelBlockResidualT, DYNAMIC, kTwoLobe, 3>(functor, rows);
      if (variables == kColored)
        return new AutoDiffCostFunction<PixelBlockResidualT, DYNAMIC, kColored, 3>(functor, rows);
      return new AutoDiffCostFunction<PixelBlockResidualT, DYNAMIC, kScalar, 3>(functor, rows);
    }
    if (variables == kTwoLobe)
      return new AutoDiffCostFunction<PixelBlockResidualT, DYNAMIC, kTwoLobe>(functor, rows);
    if (variables == kColored)
      return new AutoDiffCostFunction<PixelBlockResidualT, DYNAMIC, kColored>(functor, rows);
    return new AutoDiffCostFunction<PixelBlockResidualT, DYNAMIC, kScalar>(functor, rows);
  }

 private:
  // light: nullptr for the precomputed cosines of the given light, else the
  // fitted light's direction. False (a rejected step) where the light has no
  // length or points straight away from the camera (no half vector).
  template <typename T>
  bool Evaluate(const T* const variables, const T* const light, T* residuals) const {
    const PixelSamples& s = *span_.samples;
    T l[3] = {T(0.0), T(0.0), T(1.0)}, h[3] = {T(0.0), T(0.0), T(1.0)};
    T v_dot_h(s.v_dot_h);
    if (light && !LightAndHalfVector(light, l, h)) return false;
    if (light) v_dot_h = h[2];
    T material[kNumMaterialParameters];
    span_.parameterization.ToMaterial(variables, material);
    // The cosines: precomputed for the given light, from the normals for a
    // fitted one.
    const auto sub = [&](uint32_t j) {
      return light ? FittedLightCosines(s.sub_nx[j], s.sub_ny[j], s.sub_nz[j], l, h, v_dot_h)
                   : GivenLightSubCosines(s, j, v_dot_h);
    };
    const auto pixel = [&](size_t i) {
      return light ? FittedLightCosines(s.nx[i], s.ny[i], s.nz[i], l, h, v_dot_h)
                   : GivenLightCosines(s, i, v_dot_h);
    };
    T* r = residuals;
    for (size_t i = span_.begin; i < span_.end; ++i) {
      const std::array<T, Model::kNumBasis> basis =
          AveragedBasis<Model>(s, i, material, span_.settings, sub, pixel, light != nullptr);
      const double scale = ResidualScale(s, i);
      for (int c = 0; c < 3; ++c) {
        // ks per channel: ks_r, ks_g, ks_b (copies of ks_r for scalar ks).
        const T prediction = ModelChannel<Model>(basis, material, c, true);
        *r++ = FinishResidual(prediction - T(s.value[3 * i + c]), s.censored[i], span_.loss, scale);
      }
    }
    return true;
  }

  // l = light / |light| and h = normalize(l + v), v = +z (orthographic
  // camera). False where the light has no length or points straight away
  // from the camera (no half vector).
  template <typename T>
  static bool LightAndHalfVector(const T* light, T* l, T* h) {
    using std::sqrt;
    const T norm = sqrt(light[0] * light[0] + light[1] * light[1] + light[2] * light[2]);
    if (!(norm > T(1e-12))) return false;
    for (int a = 0; a < 3; ++a) l[a] = light[a] / norm;
    const T hz = l[2] + T(1.0);
    const T h_norm2 = l[0] * l[0] + l[1] * l[1] + hz * hz;
    if (!(h_norm2 > T(kMinHalfVectorNorm2))) return false;
    const T h_norm = sqrt(h_norm2);
    h[0] = l[0] / h_norm;
    h[1] = l[1] / h_norm;
    h[2] = hz / h_norm;
    return true;
  }

  PixelBlockSpan<Model> span_;
};

using PixelBlockResidual = PixelBlockResidualT<CookTorranceModel>;

}  // namespace ctfit
