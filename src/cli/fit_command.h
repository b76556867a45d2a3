#pragma once
// `ctfit fit`: the material of a sphere from its image(s).

#include <CLI/CLI.hpp>

namespace ctfit::cli {
// Returns a function that runs the command once CLI11 has parsed.
std::function<int()> SetupFitCommand(CLI::App& app);
}  // namespace ctfit::cli
