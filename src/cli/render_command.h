#pragma once
// `ctfit render`: a synthetic sphere of a given material.

#include <CLI/CLI.hpp>

namespace ctfit::cli {
// Returns a function that runs the command once CLI11 has parsed.
std::function<int()> SetupRenderCommand(CLI::App& app);
}  // namespace ctfit::cli
