#pragma once
#include <CLI/CLI.hpp>

namespace ctfit::cli {
// `ctfit render`: a synthetic sphere of a given material.
// Returns a function that runs the command once CLI11 has parsed.
std::function<int()> SetupRenderCommand(CLI::App& app);
}  // namespace ctfit::cli
