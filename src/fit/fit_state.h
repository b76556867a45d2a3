#pragma once
// What the stages of one fit share (fit_material.cc runs them in order:
// select -> start -> footprints -> eta -> solve -> uncertainty -> diagnose).
// Each stage reads what the ones before it left here and adds its part; the
// result accumulates in `result`.

#include <ceres/ceres.h>

#include <chrono>
#include <memory>
#include <optional>
#include <vector>

#include "ctfit/fit/fit_material.h"
#include "ctfit/fit/parameterization.h"
#include "ctfit/fit/pixel_samples.h"
#include "eta_decision.h"
#include "geometry_uncertainty.h"
#include "material_problem.h"
#include "scan_internal.h"

namespace ctfit::fit_internal {

using Clock = std::chrono::steady_clock;
using ParameterColumn = Eigen::Matrix<double, kNumMaterialParameters, 1>;

// What a later round of the circle refinement takes from the round before:
// its material as the start and its verdict on eta; and how far the circles
// have moved from their measured values (fit_material.cc).
struct Round {
  Clock::time_point started = Clock::now();  // of the whole fit, for progress lines
  std::optional<Material> start;
  std::optional<EtaDecision> eta_decision;
  std::vector<Eigen::Vector3d> circle_offset;
  // Out: the Gauss-Newton step of each estimated circle, its first
  // observation, and the circles' posterior covariance.
  Eigen::VectorXd circle_step;
  std::vector<size_t> circle_owner;
  Eigen::MatrixXd circle_covariance;
};

struct FitState {
  FitState(const std::vector<Observation>& observations, const FitOptions& options, Round* round);

  const std::vector<Observation>& observations;
  const FitOptions& options;
  Round& round;
  const Clock::time_point t0 = Clock::now();

  // The held values: --fix'ed ones, and eta where it is held at its prior.
  FixedParameters fixed;
  // Held in the optimiser: the --fix'ed parameters, and with scalar ks the
  // ks_g and ks_b slots (copies of ks_r, parameterization.h).
  std::vector<int> held_always;
  bool colored = false;
  bool ks_free = true;
  int threads = 1;
  MaterialProblem::Settings settings;
  Parameterization parameterization{1.0, true, true};
  // The lights: unit 3-vectors, one per observation, fitted with fit_light.
  std::vector<Eigen::Vector3d> lights;

  // Selection (select.cc).
  PixelSelection selection;  // the options', with the footprint tolerance the noise allows
  bool large = false;        // held as a subset, then aggregated (large_selection.h)
  size_t candidates = 0;
  int subset_stride = 1;
  double subset_bright = 0.0;
  std::vector<PixelSamples> samples;
  size_t total = 0;           // selected pixels
  size_t sample_count = 0;    // samples after aggregation
  double signal_level = 0.0;  // median luminance of the selection

  // Start (start.cc).
  std::vector<MaterialVector> starts;
  std::vector<double> polished_cost;  // per start, on the polish subsample
  double polish_variance = 0.0;       // residual variance of the best polish
  size_t polish_pixels = 0;
  size_t best_start = 0;
  bool decide_eta = false;
  // The start scan's lobe table, which the tone check's scans of the same
  // pixels take (scan_internal.h).
  ScanLobeTable scan_lobes;
  // The start scan's best squared error and the held values it scanned
  // under: the tone check's scan of the decoded values is the same scan
  // (the same subsample of the same samples) while neither has changed.
  struct StartScan {
    FixedParameters fixed;
    double sse = 0.0;
  };
  std::optional<StartScan> start_scan;

  // Solve (solve.cc).
  GeometryPrior prior;
  MaterialVector variables{};
  std::unique_ptr<MaterialProblem> problem;
  ceres::Solver::Summary summary;
  std::vector<int> held;
  std::vector<int> at_bound;  // non-negative weights held at 0 (the active set)
  ParameterColumn gradient = ParameterColumn::Zero();
  ParameterColumn curvature = ParameterColumn::Zero();
  double residual_count = 0.0;  // independent residuals: 3 per sample
  int free_count = 0;
  double residual_variance = 0.0;
  MaterialVector params{};           // the solution, material slots
  GeometryScratch geometry_scratch;  // the eta decision's and the covariance's

  FitResult result;

  // The fitted lights' parameter blocks: empty unless fit_light.
  std::vector<double*> LightBlocks(std::vector<Eigen::Vector3d>* values) const;
  // The observations under the current lights.
  std::vector<Observation> ObservationsAtLights() const {
    return ObservationsWithLights(observations, lights);
  }
  // Adds the time since the last lap to *into.
  void Lap(double* into);

 private:
  Clock::time_point phase_ = Clock::now();
};

double SecondsSince(Clock::time_point t0);

// The stages, in order (each in its own file).
void SelectSamples(FitState* state);       // select.cc: pixels, signal, footprint tolerance
void ReselectSamples(FitState* state);     // select.cc: again, under the current lights
void FindStart(FitState* state);           // start.cc: scan, polish, settle the lights
void AddFootprints(FitState* state);       // footprints.cc: aggregate and integrate pixels
void DecideEtaAtStart(FitState* state);    // eta_stage.cc: hold eta at its prior or not
void SolveActiveSet(FitState* state);      // solve.cc: the solve with non-negative weights
void ComputeUncertainty(FitState* state);  // uncertainty.cc: sigmas, correlations, checks
void DiagnoseHighlight(FitState* state);   // diagnostics.cc: highlight and specular share
void DiagnoseToneCurve(FitState* state);   // diagnostics.cc: the pixels' tone against the fit's

// Each parameter's verdict (verdicts.cc): user_fixed the --fix'ed values,
// held those and eta where held at its prior, at_bound the weights held at 0.
void AssignStatus(const FixedParameters& user_fixed,
                  const FixedParameters& held,
                  const std::vector<int>& at_bound,
                  bool colored,
                  FitResult* result);
// The warnings a finished fit deserves (verdicts.cc).
void AddWarnings(const std::vector<Observation>& observations,
                 const FitOptions& options,
                 const FixedParameters& fixed,
                 FitResult* result);

// Parameter names grouped for messages: "kd", "kd (r, b)", "ks (g)".
std::vector<std::string> GroupByParameter(const std::vector<int>& indices,
                                          bool colored,
                                          ModelKind model);

}  // namespace ctfit::fit_internal
