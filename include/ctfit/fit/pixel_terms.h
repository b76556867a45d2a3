#pragma once
// The per-pixel terms of a fit, written once for both residuals (the autodiff
// reference in pixel_block_residual.h and its analytic-linear twin in
// fast_pixel_block_residual.h): a model's basis averaged over the pixel's
// footprint, and the residual's censoring, robust loss and weight.

#include <array>
#include <cmath>

#include "ctfit/brdf/cook_torrance.h"
#include "ctfit/fit/parameterization.h"
#include "ctfit/fit/pixel_samples.h"
#include "ctfit/fit/robust_loss.h"

// AveragedBasis runs once per pixel in the innermost loop of every residual
// evaluation. Where the compiler declines to inline it, the parameters it
// reads escape, and a store to the residuals may alias them: what depends on
// m and eta alone can then no longer be hoisted out of the pixel loop, and the
// fast residual's pass gets measurably slower (bench/fit_bench).
#if defined(__GNUC__) || defined(__clang__)
#define CTFIT_ALWAYS_INLINE __attribute__((always_inline)) inline
#else
#define CTFIT_ALWAYS_INLINE inline
#endif

namespace ctfit {

// What a residual block evaluates: samples [begin, end) of one observation's
// PixelSamples, against Model under its settings, in the optimiser's variables
// (parameterization), through a robust loss. Both residuals take one.
template <typename Model>
struct PixelBlockSpan {
  PixelBlockSpan(const PixelSamples* samples_in,
                 size_t begin_in,
                 size_t end_in,
                 typename Model::Settings settings_in,
                 const Parameterization& parameterization_in,
                 const RobustLoss& loss_in = {})
      : samples(samples_in),
        begin(begin_in),
        end(end_in),
        settings(settings_in),
        parameterization(parameterization_in),
        loss(loss_in) {}
  int num_residuals() const { return int(3 * (end - begin)); }

  const PixelSamples* samples;
  size_t begin;
  size_t end;
  typename Model::Settings settings;
  Parameterization parameterization;
  RobustLoss loss;
};

// The model's basis terms for sample i of s: the mean over its footprint's
// sub-samples where it has one (pixel_samples.h), else at its own normal.
// sub(j) and pixel(i) give the ShadingCosines<T> of sub-sample j and sample i
// (from the given light's precomputed cosines, or a fitted light's). For an
// aggregated block under a fitted light, pixel(i)'s normal is its members'
// mean direction: the terms linear in the normal are scaled by the mean
// normal's length, which makes them the members' mean (given lights store
// that mean already).
template <typename Model, typename T, typename Sub, typename Pixel>
CTFIT_ALWAYS_INLINE std::array<T, Model::kNumBasis> AveragedBasis(
    const PixelSamples& s,
    size_t i,
    const T* p,
    const typename Model::Settings& settings,
    const Sub& sub,
    const Pixel& pixel,
    bool rescale_mean_normal) {
  if (!s.HasFootprint(i)) {
    std::array<T, Model::kNumBasis> basis = Model::Basis(pixel(i), p, settings);
    if (rescale_mean_normal && !s.mean_normal_length.empty()) {
      for (int k = 0; k < Model::kNumBasis; ++k) {
        if (Model::LinearInNormal(k)) basis[k] *= T(double(s.mean_normal_length[i]));
      }
    }
    return basis;
  }
  std::array<T, Model::kNumBasis> basis;
  {
    basis.fill(T(0.0));
    const uint32_t first = s.footprint_begin[i], last = s.footprint_begin[i + 1];
    for (uint32_t j = first; j < last; ++j) {
      const std::array<T, Model::kNumBasis> b = Model::Basis(sub(j), p, settings);
      for (int k = 0; k < Model::kNumBasis; ++k) basis[k] += b[k];
    }
    const T inverse_count(1.0 / double(last - first));
    for (T& b : basis) b *= inverse_count;
  }
  return basis;
}

// The cosines of sample i (or sub-sample j) under the given light, from the
// values PixelSamples precomputed.
template <typename T>
ShadingCosines<T> GivenLightCosines(const PixelSamples& s, size_t i, const T& v_dot_h) {
  return {T(s.n_dot_l[i]), T(s.nz[i]), T(s.n_dot_h[i]), v_dot_h};
}
template <typename T>
ShadingCosines<T> GivenLightSubCosines(const PixelSamples& s, size_t j, const T& v_dot_h) {
  return {T(s.sub_n_dot_l[j]), T(s.sub_nz[j]), T(s.sub_n_dot_h[j]), v_dot_h};
}

// The cosines at normal (nx, ny, nz) under a fitted light l with half vector h.
template <typename T>
ShadingCosines<T> FittedLightCosines(
    double nx, double ny, double nz, const T* l, const T* h, const T& v_dot_h) {
  return {nx * l[0] + ny * l[1] + nz * l[2], T(nz), nx * h[0] + ny * h[1] + nz * h[2], v_dot_h};
}

// The residual of one channel, prediction - value, as the cost sees it. A
// saturated (censored) pixel only says the truth is not darker than its
// value: a prediction above it costs nothing (a one-sided residual). Then the
// robust loss's transform and the sample's weight sqrt(w) (an aggregated
// block counts its pixels). With T = ceres::Jet<double, 1> seeded with
// derivative 1, the result's derivative is d(residual)/d(prediction).
template <typename T>
T FinishResidual(T residual, bool censored, const RobustLoss& loss, double scale) {
  using std::fmin;
  if (censored) residual = fmin(residual, T(0.0));
  return (loss.kind == LossKind::kNone ? residual : loss.Apply(residual)) * scale;
}

// sqrt of sample i's weight (1 for unweighted samples).
inline double ResidualScale(const PixelSamples& s, size_t i) {
  return s.weight.empty() ? 1.0 : std::sqrt(double(s.weight[i]));
}

}  // namespace ctfit
