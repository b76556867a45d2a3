#pragma once
// Does a fit's pixels determine eta? Asked at the polished start, before the
// solve, so that an undetermined eta never sends the optimiser crawling along
// the flat valley ks F = const (docs/conventions.md, "Verdicts").
//
// Linearized at the start x0, the estimate of r = (eta - 1)/(eta + 1) (the
// optimiser's eta variable, parameterization.h) has the variance
// s^2 [(J^T J)^-1]_rr from pixel noise plus what the held geometry adds
// (geometry_uncertainty.h). Eta is determined when the dielectric range the
// brief names, eta 1.2 to 3, is not all compatible with the pixels: chi^2 =
// (r(eta) - r0)^2 / var_r exceeds kEtaChi2Threshold at eta 1.2 or at eta 3,
// both at the start and, where eta was then fitted, at the solution.

#include <vector>

#include "ctfit/fit/fit_material.h"
#include "geometry_uncertainty.h"
#include "material_problem.h"

namespace ctfit::fit_internal {

// 5 sigma: a part of the range is excluded far beyond chance. A 3-sigma
// threshold (9) let barely determined etas through whose linearized sigma
// was too small: on 8-bit renders under one light near the view, such etas
// lay within 2 sigma of the truth in only half the trials.
inline constexpr double kEtaChi2Threshold = 25.0;
inline constexpr double kEtaRangeLow = 1.2;
inline constexpr double kEtaRangeHigh = 3.0;

// Where eta is held at its prior, the prior's own spread: sigma 0.15 in r,
// so that its 2-sigma range r 0 to 0.5 spans eta 1 to 3, the dielectrics.
// What this spread does to the other parameters enters their sigmas (the
// pixels barely couple them to eta, or eta would have been determined).
inline constexpr double kEtaPriorSigmaR = 0.15;

// Whether `eta` with variance `eta_variance` (in eta) excludes part of the
// range at the threshold: the same test as DecideEta, at a solution.
EtaDecision TestEta(double eta, double eta_variance);

// The residual variance s^2 = sum r^2 / (N - free) of the view's samples at
// `variables` (and `lights`: one per observation where fitted, else empty);
// each sample set's residuals in *residuals.
double ResidualVariance(const FitView& view,
                        const double* variables,
                        const std::vector<double*>& lights,
                        int free_variables,
                        std::vector<std::vector<double>>* residuals);

// `fitted_lights`: empty unless the lights are fitted.
EtaDecision DecideEta(const FitView& view,
                      const MaterialVector& start_variables,
                      const std::vector<Eigen::Vector3d>& fitted_lights);

}  // namespace ctfit::fit_internal
