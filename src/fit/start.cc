// The fit's start (fit_state.h): candidate materials from a grid scan (or the
// given start), each polished on a subsample, the best kept; with fitted
// lights, scanned again under the polished lights until they settle.
#include <algorithm>
#include <limits>

#include "ctfit/fit/covariance.h"
#include "ctfit/fit/initialize.h"
#include "ctfit/geometry/sphere.h"
#include "fit_state.h"

namespace ctfit::fit_internal {
namespace {

// The candidates: the given start, or the scan's best basins; held values
// set and every slot within its bounds. Two lobes from a start of the user's
// (not a previous round's) are polished beside the scan's candidates: from
// lobes of like weight the descent can merge them into one (a saddle of the
// mixture, where the two lobes' parameters are undetermined), which a local
// solve does not leave.
void CandidateStarts(FitState* st, const std::optional<Material>& initial) {
  st->starts.clear();
  if (initial) st->starts.push_back(initial->ToVector());
  const bool users_start = initial && !st->round.start;
  if (!initial || (users_start && st->parameterization.two_lobes())) {
    const GridScanResult scan = GridScan(Subsample(st->samples, kScanPixels),
                                         st->fixed,
                                         st->options.fresnel_angle,
                                         st->colored,
                                         st->options.model,
                                         &st->scan_lobes);
    st->result.grid_cells += scan.cells;
    st->start_scan = FitState::StartScan{st->fixed, scan.sse};
    constexpr size_t kMaxStarts = 3;
    for (size_t k = 0; k < std::min(kMaxStarts, scan.candidates.size()); ++k) {
      st->starts.push_back(scan.candidates[k].second);
    }
  }
  for (MaterialVector& start : st->starts) {
    for (int i = 0; i < kNumMaterialParameters; ++i) {
      if (st->fixed[i]) start[i] = *st->fixed[i];
      start[i] = std::min(std::max(start[i], MaterialLowerBound(i, st->options.model)),
                          MaterialUpperBound(i, st->options.model));
    }
    if (!st->colored) start[kParamKsG] = start[kParamKsB] = start[kParamKs];
  }
}

// Stops a solve at the first accepted step that leaves a watched variable
// on its upper bound.
class UpperBoundArrival : public ceres::IterationCallback {
 public:
  UpperBoundArrival(const double* x,
                    const Parameterization& parameterization,
                    std::vector<int> watched)
      : x_(x), parameterization_(parameterization), watched_(std::move(watched)) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& it) override {
    if (it.iteration == 0 || !it.step_is_successful) return ceres::SOLVER_CONTINUE;
    return AtBound().empty() ? ceres::SOLVER_CONTINUE : ceres::SOLVER_TERMINATE_SUCCESSFULLY;
  }
  // The watched slots on their upper bound (Ceres projects a step onto the
  // bounds, so a variable there equals its bound).
  std::vector<int> AtBound() const {
    std::vector<int> out;
    for (int i : watched_)
      if (x_[i] >= parameterization_.UpperBound(i)) out.push_back(i);
    return out;
  }

 private:
  const double* x_;
  const Parameterization& parameterization_;
  std::vector<int> watched_;
};

// Polishes one start `x` (the lights with it, where fitted) and returns the
// solve's summary. Ceres' bounded Levenberg-Marquardt crawls while a
// variable presses on its bound: the projected step falls short of the
// model's, and the trust region shrinks at every step. A candidate from a
// metal-like basin runs eta to its upper bound, where F is flat in eta, and
// took the whole iteration budget there. So, as the full solve's active set
// (solve.cc), eta arriving at its upper bound is held there and the rest
// solved again; it is released if, at that solution, the cost falls as eta
// decreases (its gradient's sign), and solved again. Only eta's upper bound:
// the other bounds are where a degenerate capture's valley leads (a clipped
// highlight's ever taller, narrower peak runs m to its lower bound), which
// the crawl, not a faster descent, keeps the start out of.
ceres::Solver::Summary PolishOne(FitState* st,
                                 const std::vector<PixelSamples>& polish_samples,
                                 MaterialVector* x,
                                 std::vector<Eigen::Vector3d>* lights) {
  constexpr int kPolishIterations = 50;
  const Parameterization& parameterization = st->parameterization;
  const bool eta_free =
      std::find(st->held_always.begin(), st->held_always.end(), kParamEta) == st->held_always.end();
  bool eta_held = false;  // at its upper bound, which it arrived at
  ceres::Solver::Summary summary;
  int iterations = 0;
  for (int pass = 0; pass < 4 && iterations < kPolishIterations; ++pass) {
    std::vector<int> held = st->held_always;
    if (eta_held) held.push_back(kParamEta);
    std::vector<int> watched;
    if (eta_free && !eta_held && (*x)[kParamEta] < parameterization.UpperBound(kParamEta))
      watched.push_back(kParamEta);
    UpperBoundArrival watch(x->data(), parameterization, watched);
    MaterialProblem polish(
        polish_samples, parameterization, held, st->settings, x->data(), st->LightBlocks(lights));
    summary = polish.Solve(kPolishIterations - iterations, &watch);
    iterations += std::max(1, int(summary.iterations.size()) - 1);
    if (!watch.AtBound().empty()) {
      eta_held = true;
      continue;
    }
    if (!eta_held) break;
    const auto gradient = CostGradient(polish.problem(), x->data(), st->threads, nullptr);
    if (!(gradient[kParamEta] > 1e-9 * std::max(1.0, summary.final_cost))) break;
    eta_held = false;
  }
  return summary;
}

// Polishes each candidate (and the lights with it, where fitted) on a
// subsample and keeps the best; returns how far the lights moved, degrees.
double PolishStarts(FitState* st) {
  constexpr size_t kPolishPixels = 8000;
  const std::vector<PixelSamples> polish_samples = Subsample(st->samples, kPolishPixels);
  double best_cost = std::numeric_limits<double>::infinity();
  const std::vector<Eigen::Vector3d> initial_lights = st->lights;
  size_t polish_residuals = 0;
  for (const PixelSamples& p : polish_samples) polish_residuals += 3 * p.size();
  st->polish_pixels = polish_residuals / 3;
  for (size_t k = 0; k < st->starts.size(); ++k) {
    MaterialVector x = st->parameterization.FromMaterial(st->starts[k]);
    std::vector<Eigen::Vector3d> candidate_lights = initial_lights;
    const ceres::Solver::Summary summary = PolishOne(st, polish_samples, &x, &candidate_lights);
    st->polished_cost[k] = summary.final_cost;
    const MaterialVector polished = st->parameterization.ToMaterial(x);
    if (summary.final_cost < best_cost) {
      best_cost = summary.final_cost;
      st->best_start = k;
      for (size_t o = 0; o < st->lights.size(); ++o)
        st->lights[o] = candidate_lights[o].normalized();
      st->polish_variance =
          2.0 * summary.final_cost /
          std::max(1.0, double(polish_residuals) - double(kNumMaterialParameters));
    }
    st->starts[k] = polished;
  }
  double moved_deg = 0.0;
  for (size_t o = 0; o < st->lights.size(); ++o) {
    moved_deg = std::max(moved_deg, AngleBetweenDegrees(st->lights[o], initial_lights[o]));
  }
  return moved_deg;
}

}  // namespace

void FindStart(FitState* st) {
  // With fitted lights the grid scan sees the pixels under the starting
  // lights, which may be degrees off (a broad lobe's highlight is not where
  // n = h exactly); a scan under wrong lights can pick the wrong eta basin.
  // So scan, polish material and lights together, and scan again under the
  // polished lights until they stop moving.
  const std::optional<Material> initial = st->round.start ? st->round.start : st->options.initial;
  const int passes = st->options.fit_light && !initial ? 3 : 1;
  FitResult::Timing& timing = st->result.timing;
  for (int pass = 0; pass < passes; ++pass) {
    if (pass > 0) {
      ReselectSamples(st);
      st->Lap(&timing.select);
      st->parameterization = Parameterization(st->samples.front().v_dot_h,
                                              !st->fixed[kParamEta],
                                              st->ks_free,
                                              st->colored,
                                              st->options.model);
    }
    CandidateStarts(st, initial);
    st->Lap(&timing.scan);
    // Several basins (or lights to settle, or the eta decision, which is
    // taken at a polished start): polish each candidate on a subsample and
    // keep the best; the solve at full resolution starts from it.
    st->best_start = 0;
    double moved_deg = 0.0;
    st->polished_cost.assign(st->starts.size(), std::numeric_limits<double>::infinity());
    if (st->starts.size() > 1 || st->options.fit_light || st->decide_eta) {
      moved_deg = PolishStarts(st);
    }
    st->Lap(&timing.polish);
    constexpr double kSettledDegrees = 0.05;
    if (moved_deg < kSettledDegrees) break;
  }
  // Under the polished lights (a large selection: when it aggregates).
  if (st->options.fit_light && !st->large) ReselectSamples(st);
  st->Lap(&timing.select);
  st->result.pixels = st->total;
  st->result.start = st->starts[st->best_start];
}

}  // namespace ctfit::fit_internal
