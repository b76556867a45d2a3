// Unknown words answered with what was meant (command_line.h).
#include "command_line.h"

#include <algorithm>
#include <iostream>

#include "cli_common.h"
#include "ctfit/util/parse.h"

namespace ctfit::cli {
namespace {

size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diagonal = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] != b[j - 1] ? 1 : 0)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

// Words a newcomer brings from other tools, mapped to ctfit's options.
const std::vector<std::pair<std::string, std::string>>& Synonyms() {
  static const std::vector<std::pair<std::string, std::string>> synonyms = {
      {"--roughness", "--m"},
      {"--ior", "--eta"},
      {"--albedo", "--kd"},
      {"--diffuse", "--kd"},
      {"--specular", "--ks"},
      {"--verbose", "--help"},
  };
  return synonyms;
}

std::vector<std::string> CommandNames(const CLI::App& app) {
  std::vector<std::string> names;
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; }))
    names.push_back(sub->get_name());
  return names;
}

std::vector<std::string> OptionNames(const CLI::App& app) {
  std::vector<std::string> names;
  for (const CLI::Option* opt : app.get_options()) {
    for (const std::string& n : opt->get_lnames()) names.push_back("--" + n);
    for (const std::string& n : opt->get_snames()) names.push_back("-" + n);
  }
  return names;
}

// The command the parse reached, or null for ctfit itself.
const CLI::App* ParsedCommand(const CLI::App& app) {
  const std::vector<const CLI::App*> parsed =
      app.get_subcommands([](const CLI::App* sub) { return sub->parsed(); });
  return parsed.empty() ? nullptr : parsed.front();
}

std::string Prefix(const CLI::App* command) {
  return command == nullptr ? "ctfit" : "ctfit " + command->get_name();
}

int UnknownCommand(const CLI::App& app, const std::string& word) {
  const std::string near = NearestName(word, CommandNames(app));
  std::cerr << "ctfit: error: '" << word << "' is not a ctfit command"
            << (near.empty() ? "" : "; did you mean " + near + "?") << std::endl;
  std::cerr << "Commands: ";
  const std::vector<std::string> names = CommandNames(app);
  for (size_t k = 0; k < names.size(); ++k) std::cerr << (k ? ", " : "") << names[k];
  std::cerr << " (ctfit help CMD)" << std::endl;
  return kExitUsage;
}

// A bash completion script from the CLI's own definition: the commands,
// then each command's options, and file names for the rest.
std::string BashCompletion(const CLI::App& app) {
  std::string commands;
  for (const std::string& name : CommandNames(app)) commands += name + " ";
  std::string script =
      "# bash completion for ctfit: source <(ctfit completion bash)\n"
      "_ctfit() {\n"
      "  local cur=\"${COMP_WORDS[COMP_CWORD]}\" command=\"${COMP_WORDS[1]}\" words=\"\"\n"
      "  if [ \"$COMP_CWORD\" -eq 1 ]; then\n"
      "    COMPREPLY=($(compgen -W \"" +
      commands +
      "help completion -h --help -V --version\" -- \"$cur\"))\n"
      "    return\n"
      "  fi\n"
      "  case \"$command\" in\n"
      "    help) words=\"" +
      commands + "\" ;;\n    completion) words=\"bash\" ;;\n";
  for (const std::string& name : CommandNames(app)) {
    std::string options;
    for (const std::string& o : OptionNames(*app.get_subcommand(name))) options += o + " ";
    script += "    " + name + ") words=\"" + options + "\" ;;\n";
  }
  script +=
      "  esac\n"
      "  if [[ \"$cur\" == -* || \"$command\" == help || \"$command\" == completion ]]; then\n"
      "    COMPREPLY=($(compgen -W \"$words\" -- \"$cur\"))\n"
      "  else\n"
      "    COMPREPLY=($(compgen -f -- \"$cur\"))\n"
      "  fi\n"
      "}\n"
      "complete -o filenames -F _ctfit ctfit\n";
  return script;
}

}  // namespace

void AddExamples(CLI::App& app) {
  const std::vector<std::pair<std::string, std::string>> examples = {
      {"render",
       "ctfit render -o sphere.exr --m 0.3 --eta 1.5 --ks 0.4 --kd 0.5,0.3,0.2 --light 0.3,0.4,1"},
      {"fit", "ctfit fit sphere.exr --light 0.3,0.4,1 -o material.json --report report.png"},
      {"batch", "ctfit batch captures.jsonl -o materials/"},
      {"detect", "ctfit detect photo.jpg --overlay circles.png"},
      {"lights", "ctfit lights chrome/chrome.*.tga -o lights.txt"},
      {"export", "ctfit export material.json -o material.gltf"},
      {"preview", "ctfit preview material.json --beside photo.png -o compare.png"},
  };
  for (const auto& [name, example] : examples) {
    app.get_subcommand(name)->footer("\nExample:\n  " + example);
  }
  app.footer("\nRun 'ctfit help CMD' for a command's options and an example.");
}

std::string NearestName(const std::string& word, const std::vector<std::string>& names) {
  for (const std::string& n : names) {
    if (ToLower(n) == ToLower(word)) return n;
  }
  for (const auto& [from, to] : Synonyms()) {
    if (from == word && std::find(names.begin(), names.end(), to) != names.end()) return to;
  }
  std::string best;
  size_t best_distance = std::max<size_t>(1, word.size() / 3) + 1;
  for (const std::string& n : names) {
    const size_t d = EditDistance(ToLower(word), ToLower(n));
    if (d < best_distance) {
      best = n;
      best_distance = d;
    }
  }
  return best;
}

std::optional<int> HandleCommandWord(CLI::App& app, int argc, char** argv) {
  if (argc < 2) {
    std::cerr << app.help() << std::endl;
    return kExitUsage;
  }
  const std::string word = argv[1];
  if (word.empty() || word[0] == '-') return std::nullopt;
  if (word == "help") {
    if (argc == 2) {
      std::cout << app.help() << std::endl;
      return kExitOk;
    }
    CLI::App* command = nullptr;
    try {
      command = app.get_subcommand(argv[2]);
    } catch (const CLI::OptionNotFound&) {
      return UnknownCommand(app, argv[2]);
    }
    std::cout << command->help() << std::endl;
    return kExitOk;
  }
  if (word == "completion") {
    if (argc == 3 && std::string(argv[2]) == "bash") {
      std::cout << BashCompletion(app);
      return kExitOk;
    }
    std::cerr << "ctfit completion: error: give the shell: ctfit completion bash" << std::endl;
    return kExitUsage;
  }
  const std::vector<std::string> names = CommandNames(app);
  if (std::find(names.begin(), names.end(), word) == names.end()) return UnknownCommand(app, word);
  return std::nullopt;
}

int ReportParseError(CLI::App& app, const CLI::ParseError& e) {
  const CLI::App* command = ParsedCommand(app);
  const CLI::App& scope = command == nullptr ? app : *command;
  std::string message = e.what();
  std::vector<std::string> extras = scope.remaining();
  if (command != nullptr && extras.empty()) extras = app.remaining();
  const auto unknown = std::find_if(extras.begin(), extras.end(), [](const std::string& s) {
    return s.size() > 1 && s[0] == '-';
  });
  // An unknown option is the cause whatever CLI11 noticed first (a missing
  // subcommand, a required option), and is named alone, not with its value.
  if (unknown != extras.end()) {
    const std::string near = NearestName(*unknown, OptionNames(scope));
    message = "unknown option " + *unknown + (near.empty() ? "" : "; did you mean " + near + "?");
  } else if (dynamic_cast<const CLI::ExtrasError*>(&e) != nullptr && !extras.empty()) {
    message = "unexpected argument '" + extras.front() + "'";
  }
  std::cerr << Prefix(command) << ": error: " << message << std::endl;
  std::cerr << "Run '" << Prefix(command) << " --help' for more information." << std::endl;
  return kExitUsage;
}

}  // namespace ctfit::cli
