#pragma once
#include <CLI/CLI.hpp>

namespace ctfit::cli {
// `ctfit preview`: a render of a fitted material, optionally beside a photo.
std::function<int()> SetupPreviewCommand(CLI::App& app);
}  // namespace ctfit::cli
