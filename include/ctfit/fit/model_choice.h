#pragma once
// Choosing between ctfit's models (`fit --model auto`): fit each, and keep
// the one that predicts best what it was not fitted to. With four or more
// images the odd-numbered (1st, 3rd, ...) are fitted and the even-numbered
// predicted (cross-validation on held-out lights); with fewer, every image is
// fitted and the Bayesian information criterion BIC = n ln(RSS/n) + k ln(n)
// decides (n residuals, k free parameters).

#include <string>
#include <vector>

#include "ctfit/fit/fit_material.h"
#include "ctfit/fit/observation.h"

namespace ctfit {

struct ModelScore {
  ModelKind model = ModelKind::kCookTorrance;
  bool usable = false;                // the fit converged to a usable result
  std::string failure;                // why not, where not usable
  double train_relative_rmse = 0;     // sqrt(sum r^2 / sum I^2) on the fitted images
  double held_out_relative_rmse = 0;  // on the held-out images (cross-validation only)
  double bic = 0;                     // BIC on all images (fewer than four images only)
  int free_parameters = 0;
};

struct ModelChoice {
  ModelKind chosen = ModelKind::kCookTorrance;
  bool cross_validated = false;  // held-out images decided; else BIC
  std::vector<ModelScore> scores;
  std::string reason;  // one sentence: which won, on what, by how much
};

// Fits every model of ModelKind with `options` (its model ignored; its
// progress silenced) and chooses. Throws std::invalid_argument if no model
// gives a usable fit.
ModelChoice ChooseModel(const std::vector<Observation>& observations, const FitOptions& options);

// The rows of the table `fit --model auto` prints: a header, then one line
// per model.
std::vector<std::string> ModelChoiceTable(const ModelChoice& choice);

}  // namespace ctfit
