// Whether a capture's pixels determine eta: the linearized range test at a
// start or a solution (eta_decision.h).
#include "eta_decision.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace ctfit::fit_internal {

namespace {

// The decision for an estimate r0 of r with variance var_r: chi^2 of the
// range's ends against it (eta_decision.h).
EtaDecision RangeTest(double r0, double var_r) {
  EtaDecision d;
  d.tested = true;
  d.threshold = kEtaChi2Threshold;
  d.sigma_r = std::sqrt(var_r);
  const bool usable = var_r > 0 && std::isfinite(var_r);
  auto chi2 = [&](double eta) {
    const double dr = EtaToR(eta) - r0;
    return usable ? dr * dr / var_r : 0.0;
  };
  d.chi2_low = chi2(kEtaRangeLow);
  d.chi2_high = chi2(kEtaRangeHigh);
  d.determined = usable && std::max(d.chi2_low, d.chi2_high) > d.threshold;
  return d;
}

}  // namespace

EtaDecision TestEta(double eta, double eta_variance) {
  const double slope = 2.0 / ((eta + 1.0) * (eta + 1.0));  // dr/deta
  return RangeTest(EtaToR(eta), eta_variance * slope * slope);
}

double ResidualVariance(const FitView& view,
                        const double* variables,
                        const std::vector<double*>& lights,
                        int free_variables,
                        std::vector<std::vector<double>>* residuals) {
  residuals->resize(view.samples.size());
  double sum = 0.0;
  size_t count = 0;
  for (size_t k = 0; k < view.samples.size(); ++k) {
    const PixelSamples& s = view.samples[k];
    std::vector<double>& r = (*residuals)[k];
    const double* light = lights.empty() ? nullptr : lights.at(size_t(s.observation));
    SampleResiduals(s, view.parameterization, view.settings, variables, light, &r);
    for (double v : r) sum += v * v;
    count += r.size();
  }
  return sum / std::max(1.0, double(count) - free_variables);
}

EtaDecision DecideEta(const FitView& view,
                      const MaterialVector& start_variables,
                      const std::vector<Eigen::Vector3d>& fitted_lights) {
  const Parameterization& parameterization = view.parameterization;
  const std::vector<int>& held = view.held;
  const MaterialProblem::Settings& settings = view.settings;
  MaterialVector x = start_variables;
  std::vector<Eigen::Vector3d> lights = fitted_lights;
  std::vector<double*> pointers;
  for (Eigen::Vector3d& l : lights) pointers.push_back(l.data());
  MaterialProblem problem(view.samples, parameterization, held, settings, x.data(), pointers);
  const int free_count =
      parameterization.NumVariables() - int(std::count_if(held.begin(), held.end(), [&](int i) {
        return i < parameterization.NumVariables();
      }));
  std::vector<std::vector<double>> at;
  const double s2 = ResidualVariance(view, x.data(), pointers, free_count, &at);
  GeometryJacobian geometry = ComputeGeometryJacobian(view, x.data(), pointers, nullptr, &at);
  geometry.residual_variance = s2;
  const VariableCovariance cov = ComputeVariableCovariance(
      problem.problem(), x.data(), held, settings.threads, pointers, &geometry);
  const double var = cov.ok ? s2 * cov.covariance(kParamEta, kParamEta) +
                                  cov.geometry_covariance(kParamEta, kParamEta)
                            : std::numeric_limits<double>::infinity();
  return RangeTest(parameterization.eta_as_r() ? x[kParamEta] : EtaToR(x[kParamEta]), var);
}

}  // namespace ctfit::fit_internal
