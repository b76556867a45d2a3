#pragma once
// Many captures in one process: each manifest entry fitted (RunFitJob) into
// DIR/NAME.json, several at a time, resumable, with one failing capture
// recorded and never stopping the rest. `ctfit batch` and ctfit.batch in
// Python (one task per capture on a Dask cluster) run the same steps.

#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "ctfit/app/batch_manifest.h"

namespace ctfit {

struct BatchOptions {
  std::string out_dir;
  // Captures fitted at once; 0: one per core. With more than one, each fit
  // runs on one thread (the captures share the cores instead).
  int jobs = 0;
  // false: fit every capture again, even where its output is up to date.
  bool resume = true;
};

// How far a batch is, after each capture.
struct BatchProgress {
  int done = 0;  // fitted, skipped or failed
  int total = 0;
  int failed = 0;
  int skipped = 0;
  double elapsed_s = 0.0;
  double eta_s = 0.0;  // remaining, at the pace of the captures fitted so far
};

// One capture's row of DIR/summary.jsonl: line, name, output, status
// ("fitted", "skipped": up to date, or "failed"), exit_code (0, or the
// CLI's 2 usage, 3 file, 4 no usable fit), error, seconds, and from the
// material JSON model, rmse, converged, parameters, verdicts, warnings.
using CaptureOutcome = nlohmann::json;

// Fits one entry into options.out_dir (or skips it as up to date), never
// throwing for the capture's own problems: they are its outcome. `threads`
// is the fit's (0: all cores).
CaptureOutcome RunBatchEntry(const BatchEntry& entry, const BatchOptions& options, int threads);

// Every entry, options.jobs at a time; `progress` (may be empty) is called
// after each capture, from one thread at a time. Returns the outcomes in
// manifest order, written also as DIR/summary.jsonl and DIR/summary.csv.
std::vector<CaptureOutcome> RunBatch(const std::vector<BatchEntry>& entries,
                                     const BatchOptions& options,
                                     const std::function<void(const BatchProgress&)>& progress);

// DIR/summary.jsonl (one outcome per line) and DIR/summary.csv (one row per
// capture: name, status, exit code, seconds, rmse, each parameter and its
// verdict, the error), both atomically.
void WriteBatchSummary(const std::string& out_dir, const std::vector<CaptureOutcome>& outcomes);

// Whether every outcome is fitted or skipped.
bool AllSucceeded(const std::vector<CaptureOutcome>& outcomes);

}  // namespace ctfit
