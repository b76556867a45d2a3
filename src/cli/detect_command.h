#pragma once
// `ctfit detect`: the spheres in an image, to sub-pixel accuracy.

#include <CLI/CLI.hpp>

namespace ctfit::cli {
// Returns a function that runs the command once CLI11 has parsed.
std::function<int()> SetupDetectCommand(CLI::App& app);
}  // namespace ctfit::cli
