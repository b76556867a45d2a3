// Exit codes from exceptions, log lines, and results to a file or stdout.
#include "cli_common.h"

#include <unistd.h>

#include <algorithm>
#include <iostream>

#include "ctfit/util/atomic_file.h"

namespace ctfit::cli {

namespace {
bool quiet = false;          // one command runs per process
bool progress_open = false;  // a progress line on the terminal awaits its end

// Ends an updating progress line before another line is printed.
void EndProgressLine() {
  if (progress_open) std::cerr << "\n";
  progress_open = false;
}
}  // namespace

int RunGuarded(const std::string& command, const std::function<int()>& body) {
  auto fail = [&](const char* what, int code) {
    // One line, whatever the libraries put in their messages.
    std::string line = what;
    while (!line.empty() && (line.back() == '\n' || line.back() == ' ')) line.pop_back();
    for (size_t at; (at = line.find('\n')) != std::string::npos;) line.replace(at, 1, "; ");
    EndProgressLine();
    std::cerr << "ctfit " << command << ": error: " << line << std::endl;
    return code;
  };
  try {
    return body();
  } catch (const FitFailure& e) {
    return fail(e.what(), kExitFitFailed);
  } catch (const std::invalid_argument& e) {
    return fail(e.what(), kExitUsage);
  } catch (const std::bad_alloc&) {
    return fail("out of memory", kExitBadInput);
  } catch (const std::exception& e) {
    return fail(e.what(), kExitBadInput);
  }
}

void OneValuePerOccurrence(CLI::App* command) {
  for (CLI::Option* option : command->get_options()) {
    if (option->nonpositional() &&
        option->get_items_expected_max() >= CLI::detail::expected_max_vector_size) {
      option->allow_extra_args(false);
    }
  }
}

void Log(const std::string& command, const std::string& message) {
  if (quiet) return;
  EndProgressLine();
  std::cerr << "ctfit " << command << ": " << message << std::endl;
}

void Progress(const std::string& command, const std::string& message) {
  if (quiet) return;
  static const bool terminal = isatty(STDERR_FILENO) != 0;
  if (!terminal) {
    std::cerr << "ctfit " << command << ": " << message << std::endl;
    return;
  }
  // Carriage return and erase to the end of the line: one line, updated.
  std::cerr << "\r\033[K"
            << "ctfit " << command << ": " << message << std::flush;
  progress_open = true;
}

std::function<void(const std::string&)> LogFor(const std::string& command) {
  return [command](const std::string& line) { Log(command, line); };
}

void LogResult(const std::string& command, const std::string& message) {
  EndProgressLine();
  std::cerr << "ctfit " << command << ": " << message << std::endl;
}

void Warn(const std::string& command, const std::string& message) {
  EndProgressLine();
  std::cerr << "ctfit " << command << ": warning: " << message << std::endl;
}

bool Quiet() { return quiet; }

void AddMinConfidenceOption(CLI::App* command, double* value, const std::string& below) {
  command
      ->add_option("--min-confidence",
                   *value,
                   "How much a detected circle's shading must look like a sphere's, 0-1 (see "
                   "docs/conventions.md); " +
                       below)
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
}

void AddQuietFlag(CLI::App* command) {
  command->add_flag("-q,--quiet",
                    quiet,
                    "No progress or 'wrote' lines (a fit's summary and warnings still show)");
}

void CheckOutputs(const std::vector<std::string>& outputs, const std::vector<std::string>& inputs) {
  for (const std::string& out : outputs) {
    if (!out.empty()) CheckOutputPath(out);
  }
  for (const std::string& out : outputs) {
    if (!out.empty()) CheckOutputIsNotAnInput(out, inputs);
  }
}

double Median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
  return values[values.size() / 2];
}

void WriteOutput(const std::string& path, const std::string& text) {
  if (path.empty()) {
    std::cout << text;
  } else {
    WriteTextFileAtomically(path, text);
  }
}

}  // namespace ctfit::cli
