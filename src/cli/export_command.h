#pragma once
// `ctfit export`: a fitted material in another renderer's format.

#include <CLI/CLI.hpp>

namespace ctfit::cli {
// Returns a function that runs the command once CLI11 has parsed.
std::function<int()> SetupExportCommand(CLI::App& app);
}  // namespace ctfit::cli
