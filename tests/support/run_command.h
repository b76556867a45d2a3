#pragma once
// Running the real ctfit binary (or any shell command) from a test: exit code
// and stdout+stderr together.
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace ctfit::testing {

struct CommandResult {
  int code;            // the exit status; 128 + signal if killed
  std::string output;  // stdout and stderr together
};

inline CommandResult RunShell(const std::string& command) {
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  std::string out;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) out.append(buf.data(), n);
  const int status = pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status), out};
}

inline CommandResult RunCtfit(const std::string& args) {
  return RunShell(std::string(CTFIT_BINARY) + " " + args);
}

}  // namespace ctfit::testing
