#pragma once
#include <CLI/CLI.hpp>

namespace ctfit::cli {
// `ctfit detect`: the spheres in an image, to sub-pixel accuracy.
std::function<int()> SetupDetectCommand(CLI::App& app);
}  // namespace ctfit::cli
