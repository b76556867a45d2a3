// The state the stages of one fit share (fit_state.h).
#include "fit_state.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <thread>

namespace ctfit::fit_internal {
namespace {

// The circles' and given lights' uncertainty, as the geometry Jacobian wants it.
GeometryPrior MakeGeometryPrior(const std::vector<Observation>& observations,
                                const FitOptions& options,
                                const Round& round) {
  GeometryPrior prior;
  for (const Observation& o : observations) prior.circle_covariance.push_back(o.sphere_covariance);
  prior.lights_fitted = options.fit_light;
  prior.light_sigma_rad = options.light_sigma_deg * M_PI / 180.0;
  prior.circle_offset = round.circle_offset;
  return prior;
}

}  // namespace

FitState::FitState(const std::vector<Observation>& observations_in,
                   const FitOptions& options_in,
                   Round* round_in)
    : observations(observations_in),
      options(options_in),
      round(*round_in),
      fixed(options_in.fixed) {
  if (observations.empty()) throw std::invalid_argument("no observations to fit");
  for (const Observation& o : observations) lights.push_back(o.light.normalized());
  colored = options.colored_specular;
  for (int i = 0; i < kNumMaterialParameters; ++i) {
    if (fixed[i]) result.fixed.push_back(i);
    if (fixed[i] || IsNotAParameter(i, colored, options.model)) held_always.push_back(i);
  }
  ks_free = !fixed[kParamKs] && (!colored || (!fixed[kParamKsG] && !fixed[kParamKsB]));
  threads = options.num_threads > 0 ? options.num_threads
                                    : std::max(1, int(std::thread::hardware_concurrency()));
  settings = {options.fresnel_angle, size_t(options.pixels_per_block), threads, options.loss};
  // A later round of the circle refinement starts at the last round's
  // solution, which the circle's small step moves by a fraction of a sigma:
  // it need not crawl along the eta-ks valley to round-off.
  if (round.start) settings.function_tolerance = 1e-7;
  decide_eta = !fixed[kParamEta] && !options.free_eta && !round.eta_decision;
  prior = MakeGeometryPrior(observations, options, round);
}

std::vector<double*> FitState::LightBlocks(std::vector<Eigen::Vector3d>* values) const {
  std::vector<double*> out;
  if (options.fit_light) {
    for (Eigen::Vector3d& v : *values) out.push_back(v.data());
  }
  return out;
}

void FitState::Lap(double* into) {
  const Clock::time_point now = Clock::now();
  *into += std::chrono::duration<double>(now - phase_).count();
  phase_ = now;
}

double SecondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::vector<std::string> GroupByParameter(const std::vector<int>& indices,
                                          bool colored,
                                          ModelKind model) {
  std::vector<std::string> out;
  for (const ParameterGroup& g : ParameterGroups(colored, model)) {
    std::vector<std::string> channels;
    for (size_t c = 0; c < g.slots.size(); ++c) {
      if (std::find(indices.begin(), indices.end(), g.slots[c]) != indices.end())
        channels.push_back(std::string(1, "rgb"[c]));
    }
    if (channels.empty()) continue;
    std::string name = g.name;
    if (g.slots.size() == 3 && channels.size() < 3) {
      name += " (";
      for (size_t c = 0; c < channels.size(); ++c) name += (c ? ", " : "") + channels[c];
      name += ")";
    }
    out.push_back(name);
  }
  return out;
}

}  // namespace ctfit::fit_internal
