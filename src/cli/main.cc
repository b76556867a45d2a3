// ctfit: measures a Cook-Torrance material from pictures of a sphere.
// A thin dispatcher: each subcommand lives in its own file.
#include <glog/logging.h>
#include <malloc.h>

#include <CLI/CLI.hpp>
#include <climits>

#include "batch_command.h"
#include "cli_common.h"
#include "command_line.h"
#include "ctfit/version.h"
#include "detect_command.h"
#include "export_command.h"
#include "fit_command.h"
#include "lights_command.h"
#include "preview_command.h"
#include "render_command.h"

int main(int argc, char** argv) {
  // One run allocates and frees a few large buffers in turn (a decoded
  // photo, its float copy, detection maps, Ceres' Jacobian per solve).
  // glibc serves each from fresh mmap pages that the kernel faults in and
  // zeroes one by one, and unmaps them on free. From the heap, never
  // trimmed, a freed buffer's pages are reused instead. The process ends
  // soon after, so holding its peak is no cost.
  mallopt(M_MMAP_MAX, 0);
  mallopt(M_TRIM_THRESHOLD, INT_MAX);
  // Ceres logs through glog; ctfit reports problems itself (warnings in the
  // JSON and on stderr), so keep glog to fatal errors only.
  FLAGS_minloglevel = google::GLOG_FATAL;
  FLAGS_logtostderr = true;
  google::InitGoogleLogging(argv[0]);
  CLI::App app{"ctfit: fit the Cook-Torrance reflectance model to pictures of a sphere", "ctfit"};
  app.set_version_flag("-V,--version", ctfit::kCtfitVersion);
  app.require_subcommand(1);
  const std::vector<std::pair<std::string, std::function<int()>>> commands = {
      {"render", ctfit::cli::SetupRenderCommand(app)},
      {"fit", ctfit::cli::SetupFitCommand(app)},
      {"batch", ctfit::cli::SetupBatchCommand(app)},
      {"detect", ctfit::cli::SetupDetectCommand(app)},
      {"lights", ctfit::cli::SetupLightsCommand(app)},
      {"export", ctfit::cli::SetupExportCommand(app)},
      {"preview", ctfit::cli::SetupPreviewCommand(app)},
  };
  ctfit::cli::AddExamples(app);
  if (const auto code = ctfit::cli::HandleCommandWord(app, argc, argv)) return *code;
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    return ctfit::cli::ReportParseError(app, e);
  }
  for (const auto& [name, run] : commands) {
    if (app.got_subcommand(name)) return run();
  }
  return ctfit::cli::kExitUsage;
}
