#pragma once
// `ctfit lights`: light directions from a chrome ball's highlights.

#include <CLI/CLI.hpp>

namespace ctfit::cli {
// Returns a function that runs the command once CLI11 has parsed.
std::function<int()> SetupLightsCommand(CLI::App& app);
}  // namespace ctfit::cli
