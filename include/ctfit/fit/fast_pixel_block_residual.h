#pragma once
// The pixel-block residual of pixel_block_residual.h with the same values and
// an exact Jacobian at a third of the cost, for fits with given lights.
//
// The model is linear in 7 of the 9 variables: with the specular factor
// Q(m, eta) = S(m, eta) / F(c_ref, eta) (or S where ks is held, see
// parameterization.h),
//   r_c = ambient_c + kd_c max(n.l, 0) + A_c Q(m, eta) - I_c,
// (A_c = A for scalar ks) so dr_c/dA_c = Q, dr_c/dkd_c = max(n.l, 0), dr_c/dambient_c = 1 need no
// differentiation, and only Q is evaluated with dual numbers, of dimension 2
// (m and the eta slot) instead of 9. The autodiff functor stays the reference
// (tests compare the two to 1e-12) and serves fitted lights.

#include <ceres/ceres.h>
#include <ceres/jet.h>

#include "ctfit/brdf/cook_torrance.h"
#include "ctfit/fit/parameterization.h"
#include "ctfit/fit/pixel_samples.h"
#include "ctfit/fit/robust_loss.h"
#include "ctfit/material/material.h"

namespace ctfit {

class FastPixelBlockResidual final : public ceres::CostFunction {
 public:
  FastPixelBlockResidual(const PixelSamples* samples,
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
        loss_(loss) {
    set_num_residuals(int(3 * (end - begin)));
    mutable_parameter_block_sizes()->push_back(parameterization.NumVariables());
  }

  bool Evaluate(double const* const* parameters,
                double* residuals,
                double** jacobians) const override {
    using Jet = ceres::Jet<double, 2>;
    const double* x = parameters[0];
    const PixelSamples& s = *samples_;
    // The two nonlinear variables as dual numbers: m, and the eta slot
    // (r = (eta-1)/(eta+1), or eta itself where held).
    const Jet m(x[kParamM], 0);
    const Jet eta_slot(x[kParamEta], 1);
    const Jet eta =
        parameterization_.eta_as_r() ? (Jet(1.0) + eta_slot) / (Jet(1.0) - eta_slot) : eta_slot;
    const Jet inverse_fref =
        parameterization_.ks_as_amplitude()
            ? Jet(1.0) / FresnelDielectric(Jet(parameterization_.reference_cosine()), eta)
            : Jet(1.0);
    const Jet v_dot_h(s.v_dot_h);
    double* jac = jacobians ? jacobians[0] : nullptr;
    const int columns = parameterization_.NumVariables();
    double* r = residuals;
    for (size_t i = begin_; i < end_; ++i) {
      Jet specular(0.0);
      double diffuse = 0.0;
      if (s.HasFootprint(i)) {
        const uint32_t first = s.footprint_begin[i], last = s.footprint_begin[i + 1];
        for (uint32_t j = first; j < last; ++j) {
          const ShadingCosines<Jet> c{
              Jet(s.sub_n_dot_l[j]), Jet(s.sub_nz[j]), Jet(s.sub_n_dot_h[j]), v_dot_h};
          specular += CookTorranceS(c, m, eta, angle_);
          diffuse += std::max(s.sub_n_dot_l[j], 0.0);
        }
        const double inverse_count = 1.0 / double(last - first);
        specular *= inverse_count;
        diffuse *= inverse_count;
      } else {
        const ShadingCosines<Jet> c{Jet(s.n_dot_l[i]), Jet(s.nz[i]), Jet(s.n_dot_h[i]), v_dot_h};
        specular = CookTorranceS(c, m, eta, angle_);
        diffuse = std::max(s.n_dot_l[i], 0.0);
      }
      const Jet q = specular * inverse_fref;
      const double scale = s.weight.empty() ? 1.0 : std::sqrt(double(s.weight[i]));
      for (int c = 0; c < 3; ++c) {
        const int ks_slot = parameterization_.KsSlot(c);
        const double amplitude = x[ks_slot];
        double value = x[kParamAmbientR + c] + x[kParamKdR + c] * diffuse + amplitude * q.a -
                       s.value[3 * i + c];
        // d(residual)/d(value): 0 where a censored pixel's prediction is above
        // it, the robust loss's slope otherwise.
        double slope = 1.0;
        if (s.censored[i] && value > 0.0) {
          value = 0.0;
          slope = 0.0;
        }
        if (loss_.kind != LossKind::kNone) {
          const ceres::Jet<double, 1> robust = loss_.Apply(ceres::Jet<double, 1>(value, 0));
          value = robust.a;
          slope *= robust.v[0];
        }
        value *= scale;
        slope *= scale;
        *r++ = value;
        if (jac) {
          double* row = jac;
          jac += columns;
          for (int k = 0; k < columns; ++k) row[k] = 0.0;
          row[kParamM] = slope * amplitude * q.v[0];
          row[kParamEta] = slope * amplitude * q.v[1];
          row[ks_slot] = slope * q.a;
          row[kParamKdR + c] = slope * diffuse;
          row[kParamAmbientR + c] = slope;
        }
      }
    }
    return true;
  }

 private:
  const PixelSamples* samples_;
  size_t begin_;
  size_t end_;
  FresnelAngle angle_;
  Parameterization parameterization_;
  RobustLoss loss_;
};

}  // namespace ctfit
