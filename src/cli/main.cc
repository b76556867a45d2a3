// ctfit: measures a Cook-Torrance material from pictures of a sphere.
// A thin dispatcher: each subcommand lives in its own file.
#include <CLI/CLI.hpp>
#include <glog/logging.h>
#include <cstdlib>
#include <iostream>
#include <string>
#include <unistd.h>

#include "cli_common.h"
#include "detect_command.h"
#include "export_command.h"
#include "fit_command.h"
#include "lights_command.h"
#include "render_command.h"
#include "ctfit/version.h"

namespace {

// Large photos need gigabyte-sized arrays, and on virtual machines a page
// fault per 4 KiB page made first touches the slowest part of a 24 MP fit
// (6.4 s instead of 10.3 s wall with huge pages, measured). glibc >= 2.35
// backs large allocations with transparent huge pages when the tunable
// glibc.malloc.hugetlb=1 is set, and reads tunables only at startup: so ctfit
// re-executes itself once with it. CTFIT_NO_HUGEPAGES=1 turns this off.
void ReexecWithHugePages(char** argv) {
  if (std::getenv("CTFIT_NO_HUGEPAGES") || std::getenv("CTFIT_HUGEPAGES_SET")) return;
  const char* current = std::getenv("GLIBC_TUNABLES");
  std::string tunables = current ? std::string(current) + ":" : std::string();
  if (tunables.find("glibc.malloc.hugetlb") != std::string::npos) return;
  tunables += "glibc.malloc.hugetlb=1";
  setenv("GLIBC_TUNABLES", tunables.c_str(), 1);
  setenv("CTFIT_HUGEPAGES_SET", "1", 1);
  execv("/proc/self/exe", argv);
  // If exec fails, carry on in this process with ordinary pages.
  unsetenv("CTFIT_HUGEPAGES_SET");
}

}  // namespace

int main(int argc, char** argv) {
  ReexecWithHugePages(argv);
  // Ceres logs through glog; ctfit reports problems itself (warnings in the
  // JSON and on stderr), so keep glog to fatal errors only.
  FLAGS_minloglevel = google::GLOG_FATAL;
  FLAGS_logtostderr = true;
  google::InitGoogleLogging(argv[0]);
  CLI::App app{"ctfit: fit the Cook-Torrance reflectance model to pictures of a sphere"};
  app.set_version_flag("--version", ctfit::kCtfitVersion);
  app.require_subcommand(1);
  const std::vector<std::pair<std::string, std::function<int()>>> commands = {
      {"render", ctfit::cli::SetupRenderCommand(app)},
      {"fit", ctfit::cli::SetupFitCommand(app)},
      {"detect", ctfit::cli::SetupDetectCommand(app)},
      {"lights", ctfit::cli::SetupLightsCommand(app)},
      {"export", ctfit::cli::SetupExportCommand(app)},
      {"preview", ctfit::cli::SetupPreviewCommand(app)},
  };
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::string name = "";
    for (CLI::App* sub : app.get_subcommands()) name = sub->get_name();
    std::cerr << "ctfit" << (name.empty() ? "" : " " + name) << ": error: " << e.what() << std::endl;
    std::cerr << "Run with --help for more information." << std::endl;
    return ctfit::cli::kExitUsage;
  }
  for (const auto& [name, run] : commands) {
    if (app.got_subcommand(name)) return run();
  }
  return ctfit::cli::kExitUsage;
}
