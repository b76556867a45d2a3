// The fit's solve at full resolution (fit_state.h): Levenberg-Marquardt with
// an active set for the non-negative weights, and what the solution says:
// the material, the residual variance, and which weights are held at 0
// against the pixels' pull.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "ctfit/fit/covariance.h"
#include "ctfit/util/parse.h"
#include "fit_state.h"

namespace ctfit::fit_internal {
namespace {

// Progress lines for fits that run longer than a second. The active set
// solves again from iteration 0 when it releases a bound, so each line names
// its pass.
class ProgressCallback : public ceres::IterationCallback {
 public:
  ProgressCallback(std::function<void(const std::string&)> sink, Clock::time_point t0)
      : sink_(std::move(sink)), t0_(t0) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& it) override {
    if (it.iteration == 0 && called_) ++pass_;
    called_ = true;
    const double elapsed = SecondsSince(t0_);
    if (elapsed > 1.0 && elapsed - last_ > 0.5) {
      last_ = elapsed;
      char line[160];
      std::snprintf(line,
                    sizeof(line),
                    "solve, pass %d: iteration %d  cost %.6g  elapsed %.1f s",
                    pass_,
                    it.iteration,
                    it.cost,
                    elapsed);
      sink_(line);
    }
    return ceres::SOLVER_CONTINUE;
  }

 private:
  std::function<void(const std::string&)> sink_;
  Clock::time_point t0_;
  double last_ = 0.0;
  int pass_ = 1;
  bool called_ = false;
};

// "Held at 0" is said only where the pixels would take the parameter below 0
// by more than twice its uncertainty: the Gauss-Newton step -g/H from 0
// against sigma = sqrt(s^2 / H). A parameter whose truth is 0 (a render
// without ambient) sits there by noise alone. And only where that pull
// matters: a step below 0 of a thousandth of the median pixel luminance is no
// black-level problem (a near-exact render's footprint round-off pulls that
// far, far beyond its tiny noise).
void WarnHeldAtZero(FitState* st) {
  constexpr double kNegligiblePull = 1e-3;
  std::vector<int> pushed_below;
  for (int i : st->at_bound) {
    const double h = st->curvature[i];
    const double step = h > 0 ? -st->gradient[i] / h : -std::numeric_limits<double>::infinity();
    if (h > 0 && step >= -2.0 * std::sqrt(st->residual_variance / h)) continue;
    if (h > 0 && step >= -kNegligiblePull * st->signal_level) continue;
    pushed_below.push_back(i);
  }
  for (const std::string& name : GroupByParameter(pushed_below, st->colored, st->options.model)) {
    st->result.warnings.push_back(name +
                                  " is held at 0: the pixels would have it negative (a black "
                                  "level offset, or light the model does not explain)");
  }
}

// Two lobes are symmetric under exchange: the optimiser may end with the
// broader one in the core's slots. Names them so that m1 <= m2 (the core is
// the narrower), exchanging the variables themselves so that the covariance,
// taken at them, is in the same order. Not where the user held one lobe's
// slots, or one is held at its bound: then the slots say which lobe is which.
void OrderLobes(FitState* st) {
  if (!st->parameterization.two_lobes()) return;
  MaterialVector& x = st->variables;
  if (!(x[kParamM] > x[kParamM2])) return;
  for (int i : {int(kParamM), int(kParamM2), int(kParamKs), int(kParamKs2)})
    if (std::find(st->held.begin(), st->held.end(), i) != st->held.end()) return;
  std::swap(x[kParamM], x[kParamM2]);
  std::swap(x[kParamKs], x[kParamKs2]);
  x[kParamKsG] = x[kParamKsB] = x[kParamKs];
}

// The solution's material and the solve's record.
void RecordSolution(FitState* st) {
  FitResult& result = st->result;
  const ceres::Solver::Summary& summary = st->summary;
  st->params = st->parameterization.ToMaterial(st->variables);
  for (int i = 0; i < kNumMaterialParameters; ++i) {
    if (st->fixed[i]) st->params[i] = *st->fixed[i];  // exactly, whatever the mapping
  }
  result.material =
      Material::FromVector(st->params, st->options.fresnel_angle, st->colored, st->options.model);
  result.termination = ToLower(ceres::TerminationTypeToString(summary.termination_type));
  result.initial_cost = summary.initial_cost;
  result.final_cost = summary.final_cost;
  result.rmse = std::sqrt(2.0 * summary.final_cost / st->residual_count);
  bool finite = std::isfinite(result.final_cost);
  for (double v : st->params) finite = finite && std::isfinite(v);
  result.usable = finite && (summary.termination_type == ceres::CONVERGENCE ||
                             summary.termination_type == ceres::NO_CONVERGENCE ||
                             summary.termination_type == ceres::USER_SUCCESS);
  result.converged = summary.termination_type == ceres::CONVERGENCE ||
                     summary.termination_type == ceres::USER_SUCCESS;
  result.correlation.setZero();
  result.reference_cosine = st->parameterization.reference_cosine();
  result.light_sigma_deg_used = st->prior.lights_fitted ? 0.0 : st->options.light_sigma_deg;
  for (const Eigen::Matrix3d& c : st->prior.circle_covariance) {
    result.circle_sigma_px = std::max(result.circle_sigma_px, std::sqrt(c.diagonal().maxCoeff()));
  }
}

}  // namespace

void SolveActiveSet(FitState* st) {
  std::unique_ptr<ProgressCallback> callback;
  if (st->options.progress)
    callback = std::make_unique<ProgressCallback>(st->options.progress, st->round.started);
  // Ceres' bounded Levenberg-Marquardt crawls while a parameter presses on
  // its bound. So a weight that starts at its bound is held there, and
  // released only if, at the solution, the cost falls as it rises (its
  // gradient is negative); then the problem is solved again.
  const MaterialVector& start = st->starts[st->best_start];
  for (int i = kParamKs; i < kNumMaterialParameters; ++i) {
    if (!st->fixed[i] && !IsNotAParameter(i, st->colored, st->options.model) &&
        start[i] <= MaterialLowerBound(i, st->options.model)) {
      st->at_bound.push_back(i);
    }
  }
  int iterations = 0;
  for (int pass = 0; pass < 4; ++pass) {
    st->held = st->held_always;
    st->held.insert(st->held.end(), st->at_bound.begin(), st->at_bound.end());
    std::sort(st->held.begin(), st->held.end());
    st->problem = std::make_unique<MaterialProblem>(st->samples,
                                                    st->parameterization,
                                                    st->held,
                                                    st->settings,
                                                    st->variables.data(),
                                                    st->LightBlocks(&st->lights));
    st->summary =
        st->problem->Solve(std::max(1, st->options.max_iterations - iterations), callback.get());
    iterations += int(st->summary.iterations.size()) - 1;
    if (st->at_bound.empty()) break;
    st->gradient =
        CostGradient(st->problem->problem(), st->variables.data(), st->threads, &st->curvature);
    const double tolerance = 1e-9 * std::max(1.0, st->summary.final_cost);
    const size_t before = st->at_bound.size();
    st->at_bound.erase(std::remove_if(st->at_bound.begin(),
                                      st->at_bound.end(),
                                      [&](int i) { return st->gradient[i] < -tolerance; }),
                       st->at_bound.end());
    if (st->at_bound.size() == before) break;
  }
  st->result.iterations = iterations;
  st->Lap(&st->result.timing.solve);
  // Independent residuals: one per sample and channel. An aggregated sample
  // (a block's mean, weighted by its pixel count) carries its pixels'
  // information in J^T J but only one residual's worth of noise in the cost.
  // The variance of one residual, s^2 = 2 cost / (N - free parameters),
  // scales the covariance and judges the parameters held at 0.
  st->residual_count = 3.0 * double(st->sample_count);
  st->free_count = kNumMaterialParameters - int(st->held.size());
  st->residual_variance =
      2.0 * st->summary.final_cost / std::max(1.0, st->residual_count - st->free_count);
  WarnHeldAtZero(st);
  OrderLobes(st);
  RecordSolution(st);
}

}  // namespace ctfit::fit_internal
