#include "cli_common.h"

#include <iostream>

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

void Log(const std::string& command, const std::string& message) {
  std::cerr << "ctfit " << command << ": " << message << std::endl;
}

}  // namespace ctfit::cli
