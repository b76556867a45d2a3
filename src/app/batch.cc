// Running a manifest's captures: a pool of threads taking the next entry,
// each capture's failure kept as its outcome, resumption by file times.
#include "ctfit/app/batch.h"

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <thread>

#include "ctfit/app/errors.h"
#include "ctfit/util/atomic_file.h"

namespace ctfit {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

// Whether `output` exists, is newer than every input, and holds a converged
// fit (one that did not converge is written for diagnosis only).
bool UpToDate(const std::string& output, const std::vector<std::string>& inputs) {
  std::error_code error;
  const auto written = fs::last_write_time(output, error);
  if (error) return false;
  for (const std::string& input : inputs) {
    const auto changed = fs::last_write_time(input, error);
    if (error || changed >= written) return false;
  }
  try {
    std::ifstream in(output);
    return json::parse(in).at("fit").at("converged").get<bool>();
  } catch (const std::exception&) {
    return false;
  }
}

// What the summary keeps of a material JSON.
void Describe(const json& material, CaptureOutcome* outcome) {
  const json& fit = material.value("fit", json::object());
  (*outcome)["model"] = material.value("model", json::object()).value("name", "cook-torrance");
  (*outcome)["rmse"] = fit.value("rmse", json());
  (*outcome)["converged"] = fit.value("converged", json());
  (*outcome)["parameters"] = material.value("parameters", json::object());
  (*outcome)["verdicts"] = fit.value("status", json::object());
  (*outcome)["warnings"] = material.value("warnings", json::array());
}

void Fail(int code, const std::string& what, CaptureOutcome* outcome) {
  (*outcome)["status"] = "failed";
  (*outcome)["exit_code"] = code;
  (*outcome)["error"] = OneLine(what);
}

// Fits (or skips) the entry into `output`; its problems go into `outcome`.
void FitEntry(const BatchEntry& entry,
              const BatchOptions& options,
              int threads,
              const std::string& output,
              CaptureOutcome* outcome) {
  FitJobOptions job = entry.job;
  job.threads = threads;
  job.output = output;
  try {
    if (options.resume && UpToDate(output, FitJobInputs(job))) {
      std::ifstream in(output);
      Describe(json::parse(in), outcome);
      (*outcome)["status"] = "skipped";
      return;
    }
    const FitJobResult result = RunFitJob(job);
    WriteTextFileAtomically(output, result.text);
    Describe(result.json, outcome);
    (*outcome)["status"] = "fitted";
  } catch (const UsageError& e) {
    Fail(2, e.what(), outcome);
  } catch (const FitFailure& e) {
    if (!e.document.empty()) WriteTextFileAtomically(output, e.document);
    Fail(4, e.what(), outcome);
  } catch (const std::bad_alloc&) {
    Fail(3, "out of memory", outcome);
  } catch (const std::exception& e) {
    Fail(3, e.what(), outcome);
  }
}

}  // namespace

CaptureOutcome RunBatchEntry(const BatchEntry& entry, const BatchOptions& options, int threads) {
  const Clock::time_point start = Clock::now();
  CaptureOutcome outcome = {{"line", entry.line},
                            {"name", entry.name},
                            {"output", entry.name.empty() ? "" : entry.name + ".json"},
                            {"status", "fitted"},
                            {"exit_code", 0},
                            {"error", ""}};
  if (!entry.error.empty()) {
    Fail(2, entry.error, &outcome);
  } else {
    FitEntry(entry,
             options,
             threads,
             (fs::path(options.out_dir) / (entry.name + ".json")).string(),
             &outcome);
  }
  outcome["seconds"] = std::chrono::duration<double>(Clock::now() - start).count();
  return outcome;
}

std::vector<CaptureOutcome> RunBatch(const std::vector<BatchEntry>& entries,
                                     const BatchOptions& options,
                                     const std::function<void(const BatchProgress&)>& progress) {
  std::error_code error;
  fs::create_directories(options.out_dir, error);
  if (error || !fs::is_directory(options.out_dir))
    throw FileError(options.out_dir + ": cannot create the output folder (" + error.message() +
                    ")");
  const int cores = int(std::max(1u, std::thread::hardware_concurrency()));
  const int workers =
      std::max(1, std::min(options.jobs > 0 ? options.jobs : cores, int(entries.size())));
  // Concurrent captures fill the cores; one capture alone uses them all.
  const int threads = workers > 1 ? 1 : 0;
  std::vector<CaptureOutcome> outcomes(entries.size());
  std::atomic<size_t> next{0};
  std::mutex mutex;
  BatchProgress state;
  state.total = int(entries.size());
  const Clock::time_point start = Clock::now();
  auto work = [&] {
    for (size_t k; (k = next++) < entries.size();) {
      CaptureOutcome outcome = RunBatchEntry(entries[k], options, threads);
      std::lock_guard<std::mutex> lock(mutex);
      ++state.done;
      state.failed += outcome["status"] == "failed";
      state.skipped += outcome["status"] == "skipped";
      state.elapsed_s = std::chrono::duration<double>(Clock::now() - start).count();
      state.eta_s = state.elapsed_s / state.done * (state.total - state.done);
      outcomes[k] = std::move(outcome);
      if (progress) progress(state);
    }
  };
  std::vector<std::thread> pool;
  for (int w = 1; w < workers; ++w) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
  WriteBatchSummary(options.out_dir, outcomes);
  return outcomes;
}

bool AllSucceeded(const std::vector<CaptureOutcome>& outcomes) {
  for (const CaptureOutcome& o : outcomes)
    if (o["status"] == "failed") return false;
  return true;
}

}  // namespace ctfit
