#pragma once
// `ctfit preview`: a render of a fitted material, optionally beside a photo.

#include <CLI/CLI.hpp>

namespace ctfit::cli {
// Returns a function that runs the command once CLI11 has parsed.
std::function<int()> SetupPreviewCommand(CLI::App& app);
}  // namespace ctfit::cli
