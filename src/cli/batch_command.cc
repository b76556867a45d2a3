// `ctfit batch MANIFEST -o DIR`: every capture of a manifest fitted into
// DIR/NAME.json (the library's RunBatch), with a progress line, each
// failure's line, and DIR/summary.jsonl and DIR/summary.csv.
#include "batch_command.h"

#include <cmath>
#include <cstdio>

#include "cli_common.h"
#include "ctfit/app/batch.h"

namespace ctfit::cli {
namespace {

struct BatchArgs {
  std::string manifest;
  std::string out_dir;
  int jobs = 0;
  bool force = false;
};

std::string ProgressLine(const BatchProgress& p) {
  char line[160];
  std::snprintf(line,
                sizeof(line),
                "%d/%d done, %d failed, %d up to date; ETA %.0f s",
                p.done,
                p.total,
                p.failed,
                p.skipped,
                std::ceil(p.eta_s));
  return line;
}

int Run(const BatchArgs& a) {
  const std::vector<BatchEntry> entries = ReadManifest(a.manifest);
  if (entries.empty()) throw UsageError(a.manifest + ": no captures in the manifest");
  BatchOptions options;
  options.out_dir = a.out_dir;
  options.jobs = a.jobs;
  options.resume = !a.force;
  const std::vector<CaptureOutcome> outcomes = RunBatch(
      entries, options, [](const BatchProgress& p) { Progress("batch", ProgressLine(p)); });
  int fitted = 0, skipped = 0, failed = 0;
  for (const CaptureOutcome& o : outcomes) {
    const std::string status = o["status"];
    fitted += status == "fitted";
    skipped += status == "skipped";
    if (status == "failed") {
      ++failed;
      const std::string name = o["name"];
      LogResult("batch",
                (name.empty() ? "line " + std::to_string(int(o["line"])) : name) +
                    ": error: " + std::string(o["error"]));
    }
  }
  LogResult("batch",
            std::to_string(outcomes.size()) + " captures: " + std::to_string(fitted) + " fitted, " +
                std::to_string(skipped) + " up to date, " + std::to_string(failed) + " failed; " +
                a.out_dir + "/summary.csv");
  return AllSucceeded(outcomes) ? kExitOk : kExitFitFailed;
}

void AddOptions(CLI::App* sub, BatchArgs* args) {
  sub->add_option("manifest",
                  args->manifest,
                  "JSON Lines (one capture per line: images, lights or dataset, circle, mask, fix, "
                  "output, fit options) or .csv with those columns")
      ->required()
      ->check(CLI::ExistingFile);
  sub->add_option("-o,--output", args->out_dir, "Folder for NAME.json, summary.jsonl, summary.csv")
      ->required();
  sub->add_option("-j,--jobs", args->jobs, "Captures fitted at once (0 = one per core)")
      ->capture_default_str()
      ->check(CLI::Range(0, 256));
  sub->add_flag(
      "--force", args->force, "Fit every capture again (default: skip those whose JSON is newer)");
}

}  // namespace

std::function<int()> SetupBatchCommand(CLI::App& app) {
  return Subcommand<BatchArgs>(
      app, "batch", "Fit many captures listed in a manifest, several at a time", AddOptions, Run);
}

}  // namespace ctfit::cli
