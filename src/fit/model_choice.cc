// `fit --model auto`: each model fitted, scored on held-out images or by BIC,
// the best kept (model_choice.h).
#include "ctfit/fit/model_choice.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "ctfit/fit/prediction.h"

namespace ctfit {
namespace {

constexpr ModelKind kCandidates[] = {
    ModelKind::kCookTorrance, ModelKind::kCookTorrance2, ModelKind::kGltfPbr};
// Cross-validation needs images to spare: two to fit, two to predict.
constexpr size_t kMinImagesToHoldOut = 4;
// How much better (relative) a model with more free parameters must predict
// the held-out images to be chosen over a simpler one.
constexpr double kParsimony = 0.02;

FitOptions OptionsFor(const FitOptions& options, ModelKind model) {
  FitOptions o = options;
  o.model = model;
  o.fresnel_angle = ModelFresnelAngle(model, options.fresnel_angle);
  o.progress = nullptr;
  return o;
}

// The slots the fit moved: not held, not a copy of another.
int FreeParameters(const FitResult& r) {
  int k = 0;
  for (int i = 0; i < kNumMaterialParameters; ++i) {
    if (IsNotAParameter(i, r.material.colored_specular, r.material.model)) continue;
    const ParameterStatus s = r.status[size_t(i)];
    k += s == ParameterStatus::kFitted || s == ParameterStatus::kConditional ||
         s == ParameterStatus::kAmbiguous;
  }
  return k;
}

ModelScore Score(ModelKind model,
                 const std::vector<Observation>& train,
                 const std::vector<Observation>& held_out,
                 const FitOptions& options) {
  ModelScore score;
  score.model = model;
  try {
    const FitResult r = FitMaterial(train, OptionsFor(options, model));
    if (!r.usable || !r.converged) {
      score.failure = "did not converge (" + r.termination + ")";
      return score;
    }
    const PredictionError fitted = EvaluatePrediction(train, r.material, options.selection);
    score.train_relative_rmse = fitted.relative_rmse;
    score.free_parameters = FreeParameters(r);
    if (!held_out.empty()) {
      score.held_out_relative_rmse =
          EvaluatePrediction(held_out, r.material, options.selection).relative_rmse;
    } else {
      const double n = 3.0 * double(fitted.pixels);
      const double rss = fitted.rmse * fitted.rmse * n;
      score.bic = n * std::log(std::max(rss, 1e-300) / n) + score.free_parameters * std::log(n);
    }
    score.usable = true;
  } catch (const std::exception& e) {
    score.failure = e.what();
  }
  return score;
}

std::string Percent(double v) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.2f%%", 100 * v);
  return text;
}

// A model with more parameters contains the simpler one's predictions
// (cook-torrance-2 with one lobe is cook-torrance): held-out errors that
// differ by round-off are no reason for it. The fewest free parameters among
// those within kParsimony of the best is kept, and of equally simple ones the
// one that predicts better (BIC charges for parameters already).
const ModelScore* Simplest(const std::vector<ModelScore>& scores, const ModelScore* best) {
  const ModelScore* simplest = best;
  for (const ModelScore& s : scores) {
    const bool within = s.held_out_relative_rmse <= (1 + kParsimony) * best->held_out_relative_rmse;
    const bool simpler = s.free_parameters < simplest->free_parameters ||
                         (s.free_parameters == simplest->free_parameters &&
                          s.held_out_relative_rmse < simplest->held_out_relative_rmse);
    if (s.usable && within && simpler) simplest = &s;
  }
  return simplest;
}

// The cross-validated choice's reason after the chosen model's name: every
// model's held-out error, and why a better-predicting one was passed over.
std::string HeldOutReason(const ModelScore& best,
                          const std::vector<const ModelScore*>& others,
                          size_t held_out) {
  std::string reason = " predicts the " + std::to_string(held_out) + " held-out images with " +
                       Percent(best.held_out_relative_rmse) + " relative RMS";
  for (const ModelScore* other : others)
    reason += ", " + std::string(ModelKindName(other->model)) + " with " +
              Percent(other->held_out_relative_rmse);
  for (const ModelScore* other : others) {
    if (other->held_out_relative_rmse >= best.held_out_relative_rmse ||
        other->free_parameters <= best.free_parameters)
      continue;
    char text[200];
    std::snprintf(text,
                  sizeof(text),
                  "; %s predicts better by less than %.0f%% with %d free parameters against %d, "
                  "so the simpler model is kept",
                  ModelKindName(other->model),
                  100 * kParsimony,
                  other->free_parameters,
                  best.free_parameters);
    reason += text;
  }
  return reason;
}

}  // namespace

ModelChoice ChooseModel(const std::vector<Observation>& observations, const FitOptions& options) {
  ModelChoice choice;
  choice.cross_validated = observations.size() >= kMinImagesToHoldOut && !options.fit_light;
  std::vector<Observation> train, held_out;
  for (size_t k = 0; k < observations.size(); ++k) {
    // The 1st, 3rd, ... images are fitted and the 2nd, 4th, ... predicted.
    if (!choice.cross_validated || k % 2 == 0) {
      train.push_back(observations[k]);
    } else {
      held_out.push_back(observations[k]);
    }
  }
  const ModelScore* best = nullptr;
  for (ModelKind model : kCandidates)
    choice.scores.push_back(Score(model, train, held_out, options));
  for (const ModelScore& s : choice.scores) {
    if (!s.usable) continue;
    const double v = choice.cross_validated ? s.held_out_relative_rmse : s.bic;
    const double b = best ? (choice.cross_validated ? best->held_out_relative_rmse : best->bic) : 0;
    if (!best || v < b) best = &s;
  }
  if (best && choice.cross_validated) best = Simplest(choice.scores, best);
  if (!best) throw std::invalid_argument("no model gave a usable fit: " + choice.scores[0].failure);
  choice.chosen = best->model;
  std::vector<const ModelScore*> others;
  for (const ModelScore& s : choice.scores)
    if (&s != best && s.usable) others.push_back(&s);
  std::string reason = std::string(ModelKindName(best->model));
  if (choice.cross_validated) {
    reason += HeldOutReason(*best, others, held_out.size());
  } else {
    char text[160];
    std::snprintf(text,
                  sizeof(text),
                  " has the lowest BIC over %zu image%s",
                  train.size(),
                  train.size() == 1 ? "" : "s");
    reason += text;
    for (const ModelScore* other : others) {
      std::snprintf(text,
                    sizeof(text),
                    " (%.1f lower than %s's; %d and %d free parameters)",
                    other->bic - best->bic,
                    ModelKindName(other->model),
                    best->free_parameters,
                    other->free_parameters);
      reason += text;
    }
    reason += "; with four or more images the choice is cross-validated on held-out lights";
  }
  choice.reason = reason;
  return choice;
}

std::vector<std::string> ModelChoiceTable(const ModelChoice& choice) {
  std::vector<std::string> rows;
  rows.push_back(choice.cross_validated
                     ? "model            train rel. RMS  held-out rel. RMS  free parameters"
                     : "model            rel. RMS        BIC                free parameters");
  for (const ModelScore& s : choice.scores) {
    char line[200];
    if (!s.usable) {
      std::snprintf(
          line, sizeof(line), "%-16s no usable fit: %s", ModelKindName(s.model), s.failure.c_str());
    } else {
      std::snprintf(line,
                    sizeof(line),
                    "%-16s %-15s %-18s %d%s",
                    ModelKindName(s.model),
                    Percent(s.train_relative_rmse).c_str(),
                    choice.cross_validated ? Percent(s.held_out_relative_rmse).c_str()
                                           : std::to_string(s.bic).c_str(),
                    s.free_parameters,
                    s.model == choice.chosen ? "  <- chosen" : "");
    }
    rows.push_back(line);
  }
  return rows;
}

}  // namespace ctfit
