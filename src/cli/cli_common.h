#pragma once
// What every subcommand shares: exit codes and the one-line error contract
// ("ctfit <command>: error: <file or option>: <what is wrong>").

#include <functional>
#include <stdexcept>
#include <string>

namespace ctfit::cli {

enum ExitCode : int {
  kExitOk = 0,
  kExitUsage = 2,      // bad options (CLI11 errors, malformed or out-of-range values)
  kExitBadInput = 3,   // unreadable or invalid input file
  kExitFitFailed = 4,  // no sphere found, or no usable fit
};

// Thrown for a bad option value (exit 2).
struct UsageError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};
// Thrown when a fit does not give a usable result (exit 4).
struct FitFailure : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Runs `body`, mapping exceptions to exit codes and printing one error line:
// UsageError and std::invalid_argument -> 2, FitFailure -> 4, other -> 3.
int RunGuarded(const std::string& command, const std::function<int()>& body);

// Prints "ctfit <command>: <message>" on stderr (progress, summaries, warnings).
void Log(const std::string& command, const std::string& message);

}  // namespace ctfit::cli
