#pragma once
// The pixel-block residual of pixel_block_residual.h with the same values and
// an exact Jacobian without differentiating the linear variables, for fits
// with given lights.
//
// The model is linear in its offset and weights (brdf/model.h): for Cook-
// Torrance, with the specular factor Q(m, eta) = S(m, eta) / F(c_ref, eta) (or
// S where ks is held, see parameterization.h),
//   r_c = ambient_c + kd_c max(n.l, 0) + A_c Q(m, eta) - I_c,
// (A_c = A for scalar ks) so dr_c/dA_c = Q, dr_c/dkd_c = max(n.l, 0) and
// dr_c/dambient_c = 1 need no differentiation; only the basis is evaluated
// with dual numbers, of the model's nonlinear slots' dimension (m and the eta
// slot; with a second lobe m2 too) instead of 9-13, and without them where
// only the residuals are asked for. The
// per-pixel terms are pixel_terms.h's, shared with the autodiff functor, which
// stays the reference (tests hold the two equal) and serves fitted lights.

#include <ceres/ceres.h>
#include <ceres/jet.h>

#include <type_traits>

#include "ctfit/brdf/cook_torrance_model.h"
#include "ctfit/fit/parameterization.h"
#include "ctfit/fit/pixel_samples.h"
#include "ctfit/fit/pixel_terms.h"
#include "ctfit/fit/robust_loss.h"
#include "ctfit/material/material.h"

namespace ctfit {

// Model: a reflectance model (brdf/model.h); the Parameterization's
// SpecularScale scales its specular terms (IsSpecularTerm).
template <typename Model>
class FastPixelBlockResidualT final : public ceres::CostFunction {
  // One dual part per nonlinear slot of the model, padded to an even count:
  // Eigen keeps a Jet of 2 or 4 duals in whole vector registers and inlines
  // its arithmetic, but calls out of line for 3 (several times slower per
  // pixel, bench/fit_bench).
  static constexpr int kDuals = (Model::kNumNonlinear + 1) / 2 * 2;
  using Jet = ceres::Jet<double, kDuals>;

 public:
  explicit FastPixelBlockResidualT(const PixelBlockSpan<Model>& span) : span_(span) {
    set_num_residuals(span.num_residuals());
    mutable_parameter_block_sizes()->push_back(span.parameterization.NumVariables());
  }

  bool Evaluate(double const* const* parameters,
                double* residuals,
                double** jacobians) const override {
    double* jac = jacobians ? jacobians[0] : nullptr;
    // Residuals alone (a trial step's cost, a geometry difference): the same
    // terms in plain doubles, without the dual parts nobody reads.
    if (jac == nullptr) {
      Pass<double>(parameters[0], residuals, nullptr);
    } else {
      Pass<Jet>(parameters[0], residuals, jac);
    }
    return true;
  }

 private:
  // One pass over the block: the residuals, and with T = Jet the Jacobian's
  // rows into jac.
  template <typename T>
  void Pass(const double* x, double* residuals, double* jac) const {
    constexpr bool kWithJacobian = !std::is_same_v<T, double>;
    const PixelSamples& s = *span_.samples;
    // The nonlinear variables (as dual numbers for the Jacobian): m (and
    // m2), and the eta slot (r = (eta-1)/(eta+1), or eta itself where held).
    T p[kNumMaterialParameters] = {};
    for (int j = 0; j < Model::kNumNonlinear; ++j) {
      const int slot = Model::NonlinearSlot(j);
      if constexpr (kWithJacobian) {
        p[slot] = T(x[slot], j);
      } else {
        p[slot] = x[slot];
      }
    }
    p[kParamEta] = span_.parameterization.EtaFromSlot(p[kParamEta]);
    const T specular_scale = span_.parameterization.SpecularScale(p[kParamEta]);
    const T v_dot_h(s.v_dot_h);
    const auto sub = [&](uint32_t j) { return GivenLightSubCosines(s, j, v_dot_h); };
    const auto pixel = [&](size_t i) { return GivenLightCosines(s, i, v_dot_h); };
    const int columns = span_.parameterization.NumVariables();
    const bool per_channel = span_.parameterization.colored_specular();
    double* r = residuals;
    for (size_t i = span_.begin; i < span_.end; ++i) {
      // The basis as the variables weight it: the specular term times
      // ks / A where the ks slots carry the amplitude A (parameterization.h).
      std::array<T, Model::kNumBasis> basis =
          AveragedBasis<Model>(s, i, p, span_.settings, sub, pixel, false);
      for (int k = 0; k < Model::kNumBasis; ++k)
        if (Model::IsSpecularTerm(k)) basis[k] *= specular_scale;
      std::array<double, Model::kNumBasis> value;
      for (int k = 0; k < Model::kNumBasis; ++k) {
        if constexpr (kWithJacobian) {
          value[k] = basis[k].a;
        } else {
          value[k] = basis[k];
        }
      }
      const double scale = ResidualScale(s, i);
      for (int c = 0; c < 3; ++c) {
        const double prediction = ModelChannel<Model>(value, x, c, per_channel);
        if constexpr (kWithJacobian) {
          const ceres::Jet<double, 1> residual =
              FinishResidual(ceres::Jet<double, 1>(prediction - s.value[3 * i + c], 0),
                             s.censored[i],
                             span_.loss,
                             scale);
          *r++ = residual.a;
          WriteRow(basis, value, x, c, per_channel, residual.v[0], jac);
          jac += columns;
        } else {
          *r++ = FinishResidual(prediction - s.value[3 * i + c], s.censored[i], span_.loss, scale);
        }
      }
    }
  }

  // d(residual)/d(variables) for channel c: the model is linear in the
  // offset and the weights, so their columns are the basis values; m and the
  // eta slot enter through the basis' dual parts. slope: d(residual) /
  // d(prediction) after censoring, loss and weight.
  void WriteRow(const std::array<Jet, Model::kNumBasis>& basis,
                const std::array<double, Model::kNumBasis>& value,
                const double* x,
                int c,
                bool per_channel,
                double slope,
                double* row) const {
    for (int k = 0; k < span_.parameterization.NumVariables(); ++k) row[k] = 0.0;
    std::array<double, Model::kNumNonlinear> d{};
    for (int k = 0; k < Model::kNumBasis; ++k) {
      const int slot = Model::BasisSlot(k, c, per_channel);
      row[slot] += slope * value[k];
      if (!Model::DependsOnNonlinear(k)) continue;
      const double weight = slope * x[slot];
      for (int j = 0; j < Model::kNumNonlinear; ++j) d[size_t(j)] += weight * basis[k].v[j];
    }
    for (int j = 0; j < Model::kNumNonlinear; ++j) row[Model::NonlinearSlot(j)] = d[size_t(j)];
    row[Model::OffsetSlot(c)] = slope;
  }

  PixelBlockSpan<Model> span_;
};

using FastPixelBlockResidual = FastPixelBlockResidualT<CookTorranceModel>;

}  // namespace ctfit
