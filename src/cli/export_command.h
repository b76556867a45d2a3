#pragma once
#include <CLI/CLI.hpp>

namespace ctfit::cli {
// `ctfit export`: a fitted material in another renderer's format.
std::function<int()> SetupExportCommand(CLI::App& app);
}  // namespace ctfit::cli
