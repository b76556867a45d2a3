#pragma once
// The three ways a job (`ctfit fit`, one capture of `ctfit batch`, a Python
// call) fails, each carrying the one line the CLI prints after
// "ctfit <command>: error: ". The CLI maps them to exit codes 2, 3 and 4;
// Python to ValueError, OSError and ctfit.FitError.

#include <stdexcept>
#include <string>

namespace ctfit {

// A bad option value or a contradictory request.
struct UsageError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

// An input that cannot be read or is invalid, or an output that cannot be
// written.
struct FileError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The input was read but gives no usable fit: no sphere found, no signal, or
// the solver found nothing usable. `document` holds the fit's JSON where one
// was made (a fit that did not converge is written whole, for diagnosis).
struct FitFailure : std::runtime_error {
  explicit FitFailure(const std::string& what, std::string json = {})
      : std::runtime_error(what), document(std::move(json)) {}
  std::string document;
};

// An error's text as the one line the CLI prints: trailing newlines and
// spaces dropped, inner line breaks turned into "; ".
inline std::string OneLine(std::string line) {
  while (!line.empty() && (line.back() == '\n' || line.back() == ' ')) line.pop_back();
  for (size_t at; (at = line.find('\n')) != std::string::npos;) line.replace(at, 1, "; ");
  return line;
}

}  // namespace ctfit
