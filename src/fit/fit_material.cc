// The fit as a pipeline of stages over a shared state (fit_state.h), and the
// circle refinement around it: fit, step the circles, fit again.
#include "ctfit/fit/fit_material.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "ctfit/geometry/sphere.h"
#include "ctfit/util/enum_names.h"
#include "fit_state.h"

namespace ctfit {

const char* ParameterStatusName(ParameterStatus status) {
  static constexpr EnumName<ParameterStatus> kNames[] = {
      {ParameterStatus::kFitted, "fitted"},
      {ParameterStatus::kFixed, "fixed"},
      {ParameterStatus::kPrior, "prior"},
      {ParameterStatus::kConditional, "conditional"},
      {ParameterStatus::kBound, "bound"},
      {ParameterStatus::kAmbiguous, "ambiguous"},
  };
  return NameOf(status, kNames, "fitted");
}

void FitOptions::Check() const {
  if (max_iterations < 0) throw std::invalid_argument("max iterations must be >= 0");
  if (pixels_per_block < 1) throw std::invalid_argument("pixels per block must be >= 1");
  if (!(selection.rim_fraction > 0.0 && selection.rim_fraction <= 1.0)) {
    throw std::invalid_argument("rim fraction must be in (0, 1]");
  }
  if (colored_specular && !ModelAllowsColoredSpecular(model)) {
    throw std::invalid_argument(std::string("--colored-specular: the ") + ModelKindName(model) +
                                " model's highlight is white (fit a colored highlight with "
                                "--model cook-torrance)");
  }
  for (int i = 0; i < kNumMaterialParameters; ++i) {
    if (!fixed[i]) continue;
    if (!ModelUsesSlot(model, i)) {
      throw std::invalid_argument(std::string("--fix: the ") + ModelKindName(model) +
                                  " model has no such parameter");
    }
    if (IsNotAParameter(i, colored_specular, model)) {
      throw std::invalid_argument(std::string("--fix ") + MaterialParameterName(i, true, model) +
                                  " needs --colored-specular (with scalar ks, fix ks)");
    }
    const double v = *fixed[i];
    const double lower = MaterialLowerBound(i, model), upper = MaterialUpperBound(i, model);
    if (!std::isfinite(v) || v < lower || v > upper) {
      std::ostringstream s;
      s << "--fix " << MaterialParameterName(i, colored_specular, model) << "=" << v
        << " is outside [" << lower << ", " << upper << "]";
      throw std::invalid_argument(s.str());
    }
  }
  if (initial) {
    initial->Check();
    if (initial->model != model) {
      throw std::invalid_argument(std::string("the starting material is ") +
                                  ModelKindName(initial->model) + ", the fit's model " +
                                  ModelKindName(model));
    }
    if (initial->colored_specular && !colored_specular) {
      throw std::invalid_argument(
          "the starting material has ks per channel: fit it with --colored-specular");
    }
  }
  loss.Check();
  if (!(eta_prior >= kMinEta && eta_prior <= kMaxEta)) {
    std::ostringstream s;
    s << "--eta-prior " << eta_prior << " is outside [" << kMinEta << ", " << kMaxEta << "]";
    throw std::invalid_argument(s.str());
  }
  if (!(light_sigma_deg >= 0 && light_sigma_deg <= 90))
    throw std::invalid_argument("--light-sigma must be in [0, 90] degrees");
}

namespace {

using fit_internal::Clock;
using fit_internal::Round;

// One fit at the observations' circles.
FitResult FitRound(const std::vector<Observation>& observations,
                   const FitOptions& options,
                   Round* round) {
  fit_internal::FitState state(observations, options, round);
  fit_internal::SelectSamples(&state);
  fit_internal::FindStart(&state);
  fit_internal::AddFootprints(&state);
  fit_internal::DecideEtaAtStart(&state);
  fit_internal::SolveActiveSet(&state);
  fit_internal::ComputeUncertainty(&state);
  FitResult& result = state.result;
  for (Eigen::Vector3d& l : state.lights) l.normalize();
  result.lights = state.lights;
  fit_internal::DiagnoseHighlight(&state);
  fit_internal::DiagnoseToneCurve(&state);
  state.Lap(&result.timing.diagnose);
  for (size_t k = 0; k < state.samples.size(); ++k) {
    result.pixel_use.push_back(
        RecordPixelUse(observations[k], state.selection, state.samples[k], result.aggregation));
  }
  if (options.fit_light && result.light_sigma_deg.size() != state.lights.size()) {
    result.light_sigma_deg.assign(state.lights.size(), 0.0);
  }
  result.seconds = fit_internal::SecondsSince(state.t0);
  result.held_for_warnings = state.fixed;
  result.footprint_tolerance = state.selection.footprint_tolerance;
  return std::move(result);
}

// The circle refinement's test: settled when each estimated circle's step is
// under kSettledPx or under kSettledSigmas of its sigma, or after kMaxRounds.
bool CirclesSettled(const Round& round, int rounds_done) {
  constexpr int kMaxRounds = 3;
  constexpr double kSettledSigmas = 0.1;
  constexpr double kSettledPx = 0.01;
  const Eigen::VectorXd& step = round.circle_step;
  if (step.size() == 0 || rounds_done >= kMaxRounds || !step.allFinite()) return true;
  for (int i = 0; i < step.size(); ++i) {
    if (std::abs(step[i]) > kSettledPx &&
        step[i] * step[i] > kSettledSigmas * kSettledSigmas * round.circle_covariance(i, i)) {
      return false;
    }
  }
  return true;
}

// Moves each estimated circle by its step, in every observation that shares it.
void StepCircles(Round* round, std::vector<Observation>* current) {
  const Eigen::VectorXd& step = round->circle_step;
  for (size_t c = 0; c < round->circle_owner.size(); ++c) {
    const Circle old = (*current)[round->circle_owner[c]].sphere;
    const Eigen::Vector3d d = step.segment<3>(3 * int(c));
    for (size_t o = 0; o < current->size(); ++o) {
      Circle& s = (*current)[o].sphere;
      if (!SameCircle(s, old)) continue;
      s = {s.cx_px + d.x(), s.cy_px + d.y(), s.radius_px + d.z()};
      round->circle_offset[o] += d;
    }
  }
}

// The estimated circles and their sigmas, per observation.
void RecordCircles(const Round& round, const std::vector<Observation>& current, FitResult* result) {
  for (size_t o = 0; o < current.size(); ++o) result->circles.push_back(current[o].sphere);
  result->circle_sigma.assign(current.size(), Eigen::Vector3d::Zero());
  for (size_t c = 0; c < round.circle_owner.size(); ++c) {
    if (round.circle_covariance.rows() < 3 * int(c) + 3) break;
    const Eigen::Vector3d sigma =
        round.circle_covariance.block<3, 3>(3 * c, 3 * c).diagonal().cwiseMax(0.0).cwiseSqrt();
    const Circle& owner = result->circles[round.circle_owner[c]];
    for (size_t o = 0; o < current.size(); ++o) {
      if (SameCircle(result->circles[o], owner)) result->circle_sigma[o] = sigma;
    }
  }
  result->circle_offset = round.circle_offset;
}

// Eta looked determined at the start, but the solution says otherwise (or
// the solve crawled along the eta-ks valley without converging).
// Eta trades with the specular weight (a highlight fixes ks F, glTF's
// light_scale F): where the fitted eta leaves ks undetermined, its sigma
// above this fraction of its value, eta is not determined either, whatever
// the range test said (an estimate at one end of the range passes that test
// by excluding the other end alone).
constexpr double kMaxSpecularRelativeSigma = 0.5;

bool EtaFailedAtSolution(const FitResult& result) {
  const bool eta_fitted = result.status[kParamEta] == ParameterStatus::kFitted ||
                          result.status[kParamEta] == ParameterStatus::kAmbiguous;
  const double ks = result.material.ks.maxCoeff();
  const bool ks_lost =
      result.covariance_ok && ks > 0 && result.sigma[kParamKs] > kMaxSpecularRelativeSigma * ks;
  return eta_fitted && result.eta_decision.tested &&
         ((result.eta_check.tested && !result.eta_check.determined) || !result.converged ||
          ks_lost);
}

}  // namespace

FitResult FitMaterial(const std::vector<Observation>& observations, const FitOptions& options) {
  const Clock::time_point t0 = Clock::now();
  options.Check();
  if (observations.empty()) throw std::invalid_argument("no observations to fit");
  // The circles are estimated with the material (docs/conventions.md,
  // "Geometry"): fit at the measured circles, take the joint Gauss-Newton
  // step of the circles (the pixels against the measurement), and fit again
  // from there while the step matters (CirclesSettled): each step leaves an
  // error second order in the last.
  std::vector<Observation> current = observations;
  Round round;
  round.circle_offset.assign(observations.size(), Eigen::Vector3d::Zero());
  FitResult result;
  int iterations = 0;
  bool fell_back = false;
  for (int k = 0;; ++k) {
    result = FitRound(current, options, &round);
    iterations += result.iterations;
    result.circle_rounds = k + 1;
    if (!fell_back && EtaFailedAtSolution(result)) {
      // Hold eta at its prior after all, once.
      fell_back = true;
      round.eta_decision = result.eta_check.tested ? result.eta_check : result.eta_decision;
      round.eta_decision->determined = false;
      round.start = result.material;
      --k;  // not a round of the circles'
      continue;
    }
    if (CirclesSettled(round, k + 1)) break;
    StepCircles(&round, &current);
    for (size_t o = 0; o < current.size() && options.fit_light; ++o)
      current[o].light = result.lights[o];
    round.start = result.material;
    round.eta_decision = result.eta_decision;
  }
  result.iterations = iterations;
  RecordCircles(round, current, &result);
  result.seconds = fit_internal::SecondsSince(t0);
  fit_internal::AddWarnings(current, options, result.held_for_warnings, &result);
  return result;
}

}  // namespace ctfit
