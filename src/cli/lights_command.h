#pragma once
#include <CLI/CLI.hpp>

namespace ctfit::cli {
// `ctfit lights`: light directions from a chrome ball's highlights.
std::function<int()> SetupLightsCommand(CLI::App& app);
}  // namespace ctfit::cli
