// The fit's decision on eta at the polished start (fit_state.h,
// eta_decision.h): held at its prior where the capture does not determine
// it, with the specular amplitude the pixels do fix kept; or fitted, with
// the other basins that fit alike noted as roots.
#include <algorithm>
#include <cmath>

#include "fit_state.h"

namespace ctfit::fit_internal {
namespace {

// Eta held at the prior: the start's ks rescaled so that ks F(c_ref) is kept.
void HoldEtaAtPrior(FitState* st) {
  MaterialVector& start = st->starts[st->best_start];
  const double eta_prior = st->options.eta_prior;
  const double c_ref = st->parameterization.reference_cosine();
  const double ratio = st->parameterization.ReferenceFresnel(start[kParamEta]) /
                       st->parameterization.ReferenceFresnel(eta_prior);
  if (st->ks_free) {
    for (int c = 0; c < 3; ++c) start[KsParameter(c)] *= ratio;
    start[kParamKs2] *= ratio;
  }
  start[kParamEta] = eta_prior;
  st->fixed[kParamEta] = eta_prior;
  st->held_always.push_back(kParamEta);
  std::sort(st->held_always.begin(), st->held_always.end());
  st->parameterization =
      Parameterization(c_ref, false, st->ks_free, st->colored, st->options.model);
  st->result.eta_prior = eta_prior;
}

// Other basins of the eta profile that fit the polish's pixels alike.
void FindEtaRoots(FitState* st) {
  const size_t best = st->best_start;
  for (size_t k = 0; k < st->starts.size(); ++k) {
    if (k == best) continue;
    // The polish saw a subsample: the whole capture separates the roots by
    // about as many times more as it has pixels.
    const double chi2 = 2.0 * (st->polished_cost[k] - st->polished_cost[best]) /
                        st->polish_variance *
                        (double(st->sample_count) / std::max(1.0, double(st->polish_pixels)));
    const double eta_k = st->starts[k][kParamEta], eta_best = st->starts[best][kParamEta];
    if (chi2 < kEtaChi2Threshold && std::abs(eta_k - eta_best) > 0.05 * eta_best) {
      st->result.eta_roots.push_back(eta_k);
    }
  }
}

}  // namespace

void DecideEtaAtStart(FitState* st) {
  FitResult& result = st->result;
  if (st->round.eta_decision) result.eta_decision = *st->round.eta_decision;
  if (st->decide_eta) {
    const std::vector<Eigen::Vector3d> no_lights;
    const FitView view{st->samples,
                       st->observations,
                       st->lights,
                       st->prior,
                       st->parameterization,
                       st->held_always,
                       st->settings,
                       &st->geometry_scratch};
    result.eta_decision = DecideEta(view,
                                    st->parameterization.FromMaterial(st->starts[st->best_start]),
                                    st->options.fit_light ? st->lights : no_lights);
  }
  if (result.eta_decision.tested) {
    if (!result.eta_decision.determined) {
      HoldEtaAtPrior(st);
    } else if (st->starts.size() > 1 && st->polish_variance > 0) {
      FindEtaRoots(st);
    }
  }
  st->variables = st->parameterization.FromMaterial(st->starts[st->best_start]);
  st->Lap(&result.timing.eta);
}

}  // namespace ctfit::fit_internal
