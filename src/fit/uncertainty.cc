// The fit's uncertainty (fit_state.h): the joint covariance of the material,
// the estimated circles and fitted lights, plus what the given lights' and
// eta prior's spreads add; the sigmas, correlations and the checks that read
// them (eta at the solution, the specular reflectance), and each parameter's
// verdict.
#include <algorithm>
#include <cmath>

#include "ctfit/fit/covariance.h"
#include "fit_state.h"

namespace ctfit::fit_internal {
namespace {

// ks_c F(c_ref, eta) and its sigma from the material covariance `cp`, with
// the model's Fresnel. F at c_ref = v.h, where n = h and both Fresnel
// cosines agree.
void SpecularReflectance(const MaterialVector& p,
                         const MaterialMatrix& cp,
                         bool colored,
                         ModelKind model,
                         FitResult* result) {
  const double c_ref = result->reference_cosine;
  auto fresnel = [&](double eta) { return ModelFresnel(model, c_ref, eta); };
  const double f = fresnel(p[kParamEta]);
  const double step = 1e-6 * p[kParamEta];
  const double df = (fresnel(p[kParamEta] + step) - fresnel(p[kParamEta] - step)) / (2 * step);
  // With a second lobe the specular weight is ks1 + ks2 (Cook-Torrance's ks).
  const bool two_lobes = ModelUsesSlot(model, kParamKs2);
  for (int c = 0; c < 3; ++c) {
    const int ks = colored ? KsParameter(c) : kParamKs;
    const double weight = p[ks] + (two_lobes ? p[kParamKs2] : 0.0);
    result->specular_reflectance[c] = weight * f;
    // d(ks F) = F dks + ks F' deta.
    Eigen::Matrix<double, kNumMaterialParameters, 1> g =
        Eigen::Matrix<double, kNumMaterialParameters, 1>::Zero();
    g[ks] = f;
    if (two_lobes) g[kParamKs2] = f;
    g[kParamEta] = weight * df;
    const double var = g.dot(cp * g);
    result->specular_reflectance_sigma[c] = var > 0 ? std::sqrt(var) : 0.0;
  }
}

// Sigmas and correlations from the material covariance cp and its pixel-noise
// part; false where a free parameter's variance is not positive and finite.
bool SetSigmas(const MaterialMatrix& cp,
               const MaterialMatrix& noise,
               const std::vector<int>& held,
               FitResult* result) {
  bool ok = true;
  for (int i = 0; i < kNumMaterialParameters; ++i) {
    const double var = cp(i, i);
    result->sigma[i] = var > 0 ? std::sqrt(var) : 0.0;
    result->sigma_noise[i] = noise(i, i) > 0 ? std::sqrt(noise(i, i)) : 0.0;
    result->sigma_geometry[i] = var > noise(i, i) ? std::sqrt(var - noise(i, i)) : 0.0;
    const bool is_held = std::find(held.begin(), held.end(), i) != held.end();
    ok = ok && std::isfinite(var) && (is_held || var > 0);
  }
  for (int i = 0; i < kNumMaterialParameters; ++i) {
    for (int j = 0; j < kNumMaterialParameters; ++j) {
      const double d = cp(i, i) * cp(j, j);
      result->correlation(i, j) = d > 0 ? cp(i, j) / std::sqrt(d) : 0.0;
      const double dn = noise(i, i) * noise(j, j);
      result->noise_correlation(i, j) = dn > 0 ? noise(i, j) / std::sqrt(dn) : 0.0;
    }
  }
  return ok;
}

// The covariance of the optimiser's variables, with the circles estimated
// jointly, the given lights propagated and eta's prior where it is held.
VariableCovariance VariablesCovariance(FitState* st) {
  const FitView view{st->samples,
                     st->observations,
                     st->lights,
                     st->prior,
                     st->parameterization,
                     st->held,
                     st->settings,
                     &st->geometry_scratch};
  double* block = st->variables.data();
  GeometryJacobian geometry =
      ComputeGeometryJacobian(view, block, st->LightBlocks(&st->lights), &st->round.circle_owner);
  geometry.residual_variance = st->residual_variance;
  // Eta held at its prior: its spread propagates (eta_decision.h).
  std::vector<std::pair<int, double>> held_priors;
  if (st->fixed[kParamEta] && !st->options.fixed[kParamEta]) {
    const double eta = *st->fixed[kParamEta];
    const double slope = 0.5 * (1.0 + eta) * (1.0 + eta);  // deta/dr
    held_priors.push_back({kParamEta, std::pow(kEtaPriorSigmaR * slope, 2)});
  }
  return ComputeVariableCovariance(st->problem->problem(),
                                   block,
                                   st->held,
                                   st->threads,
                                   st->LightBlocks(&st->lights),
                                   &geometry,
                                   held_priors);
}

// From the variables' covariance to the material's and everything read off it.
void ReadCovariance(FitState* st, const VariableCovariance& cov) {
  FitResult& result = st->result;
  // C_p = J C_x J^T. The joint part (with the circles estimated) is for unit
  // residual variance: scaled by s^2; the given lights' part is absolute.
  // The split reported: pixel noise alone, and what the geometry adds.
  const auto jac = st->parameterization.Jacobian(st->variables);
  const double s2 = st->residual_variance;
  const MaterialMatrix noise = jac * cov.noise_only * jac.transpose() * s2;
  const MaterialMatrix cp =
      jac * cov.covariance * jac.transpose() * s2 + jac * cov.geometry_covariance * jac.transpose();
  result.covariance_ok = SetSigmas(cp, noise, st->held, &result);
  for (size_t k = 0; k < cov.light_covariance.size(); ++k) {
    double var = cov.light_covariance[k].trace() * s2;
    if (k < cov.light_geometry_covariance.size()) var += cov.light_geometry_covariance[k].trace();
    result.light_sigma_deg.push_back(var > 0 ? std::sqrt(var) * 180.0 / M_PI : 0.0);
  }
  if (result.eta_decision.tested && !st->fixed[kParamEta]) {
    // The decision again, at the solution: a start can look determined
    // where the solution's own uncertainty says otherwise.
    result.eta_check = TestEta(st->params[kParamEta], cp(kParamEta, kParamEta));
  }
  // With eta at its prior, the prior's spread is in cp: ks F(c) moves little
  // with eta (that is why eta was not determined), but not nothing.
  SpecularReflectance(st->params, cp, st->colored, st->options.model, &result);
  st->round.circle_step = cov.geometry_step;
  st->round.circle_covariance = cov.geometry_estimate_covariance;
}

}  // namespace

void ComputeUncertainty(FitState* st) {
  FitResult& result = st->result;
  if (st->options.compute_covariance && result.usable && st->free_count > 0 &&
      st->residual_count > st->free_count) {
    const VariableCovariance cov = VariablesCovariance(st);
    if (cov.ok) ReadCovariance(st, cov);
  }
  if (!result.covariance_ok)
    SpecularReflectance(
        st->params, MaterialMatrix::Zero(), st->colored, st->options.model, &result);
  AssignStatus(st->options.fixed, st->fixed, st->at_bound, st->colored, &result);
  st->Lap(&result.timing.covariance);
}

}  // namespace ctfit::fit_internal
