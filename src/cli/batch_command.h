#pragma once
// `ctfit batch`: many captures from a manifest, fitted in one process.

#include <CLI/CLI.hpp>

namespace ctfit::cli {
// Returns a function that runs the command once CLI11 has parsed.
std::function<int()> SetupBatchCommand(CLI::App& app);
}  // namespace ctfit::cli
