#pragma once
// The one-line account of a fit that the CLI prints and the report's header
// shows: each parameter with its verdict (fitted with sigma, fixed, prior,
// conditional, held at a bound, ambiguous), never an undetermined number
// printed as if measured.

#include <string>

#include "ctfit/fit/fit_material.h"

namespace ctfit {

// "m 0.2 ± 0.0004, eta 1.5 (prior: not determined by these images), ..."
std::string FitSummary(const FitResult& result);

// The same per parameter group (m, eta, ks, kd, ambient), for layouts that
// break lines; FitSummary joins them with the fit's rmse, pixels and time.
std::vector<std::string> ParameterSummaries(const FitResult& result);

}  // namespace ctfit
