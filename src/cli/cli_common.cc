// Exit codes from exceptions, log lines, and results to a file or stdout.
#include "cli_common.h"

#include <algorithm>
#include <iostream>

#include "ctfit/util/atomic_file.h"

namespace ctfit::cli {

int RunGuarded(const std::string& command, const std::function<int()>& body) {
  auto fail = [&](const char* what, int code) {
    // One line, whatever the libraries put in their messages.
    std::string line = what;
    while (!line.empty() && (line.back() == '\n' || line.back() == ' ')) line.pop_back();
    for (size_t at; (at = line.find('\n')) != std::string::npos;) line.replace(at, 1, "; ");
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

namespace {
bool quiet = false;  // one command runs per process
}  // namespace

void Log(const std::string& command, const std::string& message) {
  if (!quiet) std::cerr << "ctfit " << command << ": " << message << std::endl;
}

void LogResult(const std::string& command, const std::string& message) {
  std::cerr << "ctfit " << command << ": " << message << std::endl;
}

void Warn(const std::string& command, const std::string& message) {
  std::cerr << "ctfit " << command << ": warning: " << message << std::endl;
}

bool Quiet() { return quiet; }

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
