#pragma once
// What the command line says back to a person: the list of commands, "did
// you mean", unknown options named on their own, and `ctfit help CMD`.

#include <CLI/CLI.hpp>
#include <optional>
#include <string>
#include <vector>

namespace ctfit::cli {

// Gives each command's help an example line (`ctfit help CMD`, CMD --help).
void AddExamples(CLI::App& app);

// The name in `names` closest to `word` (case first, then edit distance, at
// most a third of the word's length), or empty where none is close.
std::string NearestName(const std::string& word, const std::vector<std::string>& names);

// Handles what comes before CLI11 parses: a bare `ctfit` (the commands, exit
// 2), `ctfit help [CMD]` (its help, exit 0), `ctfit completion bash` (a bash
// completion script from the commands' definitions) and an unknown command
// word (did you mean, exit 2). Empty where the command line is for CLI11 to parse.
std::optional<int> HandleCommandWord(CLI::App& app, int argc, char** argv);

// Prints one line for a CLI11 parse error ("ctfit fit: error: unknown option
// --roughness") and returns the usage exit code.
int ReportParseError(CLI::App& app, const CLI::ParseError& e);

}  // namespace ctfit::cli
