#pragma once
// What every subcommand shares: exit codes, the one-line error contract
// ("ctfit <command>: error: <file or option>: <what is wrong>"), and how a
// subcommand is declared and writes its result.

#include <CLI/CLI.hpp>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "ctfit/app/errors.h"

namespace ctfit::cli {

enum ExitCode : int {
  kExitOk = 0,
  kExitUsage = 2,      // bad options (CLI11 errors, malformed or out-of-range values)
  kExitBadInput = 3,   // unreadable or invalid input file
  kExitFitFailed = 4,  // no sphere found, or no usable fit
};

// The library's typed errors (ctfit/app/errors.h): a bad option value
// (exit 2), and a fit that gives no usable result (exit 4).
using ctfit::FitFailure;
using ctfit::UsageError;

// Runs `body`, mapping exceptions to exit codes and printing one error line:
// UsageError and std::invalid_argument -> 2, FitFailure -> 4, other -> 3.
int RunGuarded(const std::string& command, const std::function<int()>& body);

// Prints "ctfit <command>: <message>" on stderr (progress, summaries), unless
// the command was given -q.
void Log(const std::string& command, const std::string& message);
// A progress line: on a terminal it replaces the previous one in place, on
// a pipe or file it is a line of its own; none with -q.
void Progress(const std::string& command, const std::string& message);

// Log(command, line) as a function, for library calls that report as they go.
std::function<void(const std::string&)> LogFor(const std::string& command);

// Prints "ctfit <command>: <message>" on stderr even with -q: a result's
// summary (the fit's one line), which -q does not hide.
void LogResult(const std::string& command, const std::string& message);
// Prints "ctfit <command>: warning: <message>" on stderr, even with -q.
void Warn(const std::string& command, const std::string& message);
// Whether -q (--quiet) was given.
bool Quiet();

// Adds -q,--quiet, which every command takes: no progress or "wrote" lines.
void AddQuietFlag(CLI::App* command);
// --min-confidence in [0, 1] into *value, with what the command does below it.
void AddMinConfidenceOption(CLI::App* command, double* value, const std::string& below);

// Makes each repeatable option (a vector) take one value per occurrence,
// "--light A --light B image.png", so that options go before or after the
// positionals as in git; CLI11 would otherwise let "--light A" swallow the
// image.
void OneValuePerOccurrence(CLI::App* command);

// Adds subcommand `name` whose options (declared by `add_options`) fill one
// Args; returns what main calls once CLI11 has parsed: `run` on them, guarded.
template <typename Args>
std::function<int()> Subcommand(CLI::App& app,
                                const std::string& name,
                                const std::string& description,
                                void (*add_options)(CLI::App*, Args*),
                                int (*run)(const Args&)) {
  auto args = std::make_shared<Args>();
  CLI::App* sub = app.add_subcommand(name, description);
  add_options(sub, args.get());
  AddQuietFlag(sub);
  OneValuePerOccurrence(sub);
  return [name, args, run] { return RunGuarded(name, [&] { return run(*args); }); };
}

// Before any work: every non-empty output can be written, and none is an
// input (ctfit never overwrites one).
void CheckOutputs(const std::vector<std::string>& outputs, const std::vector<std::string>& inputs);

// The middle value (the upper one of an even count); 0 for none.
double Median(std::vector<double> values);

// `text` to the file `path`, atomically, or to stdout where `path` is empty.
void WriteOutput(const std::string& path, const std::string& text);

}  // namespace ctfit::cli
