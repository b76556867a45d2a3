// `ctfit export`: a fitted material in another renderer's format, with a
// line on how closely that renderer's model matches ctfit's.
#include "export_command.h"

#include <cstdio>
#include <filesystem>

#include "cli_common.h"
#include "ctfit/export/writers.h"
#include "ctfit/material/material_json.h"
#include "ctfit/util/parse.h"

namespace ctfit::cli {
namespace {

struct ExportArgs {
  std::string material;
  std::string to;
  std::string output;
  std::string name = "ctfit_material";
};

std::string Summary(const ExportArgs& a, ExportFormat format, const TargetParameters& p) {
  char line[400];
  std::snprintf(
      line,
      sizeof(line),
      "%s%s: alpha %.4g (roughness %.4g), ior %.4g, specular %.4g, albedo (%.3g, %.3g, %.3g); "
      "relative mismatch %.3g against the ctfit BRDF%s",
      ExportFormatName(format),
      a.output.empty() ? "" : (" -> " + a.output).c_str(),
      p.alpha,
      p.roughness,
      p.ior,
      p.specular,
      p.albedo.x(),
      p.albedo.y(),
      p.albedo.z(),
      p.mismatch,
      (p.albedo.array() > 1.0).any() ? " (albedo above 1 clamped)" : "");
  return line;
}

// --to, or where it is not given, the format whose extension -o has.
ExportFormat FormatFromArgs(const ExportArgs& a) {
  if (!a.to.empty()) return ParseExportFormat(ToLower(a.to));
  const std::string extension = ToLower(std::filesystem::path(a.output).extension().string());
  std::string known;
  for (const char* name : {"gltf", "mitsuba", "materialx", "blender"}) {
    const ExportFormat format = ParseExportFormat(name);
    if (extension == ExportExtension(format)) return format;
    known += std::string(known.empty() ? "" : ", ") + ExportExtension(format);
  }
  if (a.output.empty()) throw UsageError("--to: required when writing to stdout (no -o)");
  throw UsageError("--to: not given, and -o " + a.output + " has none of the extensions " + known);
}

int Run(const ExportArgs& a) {
  const ExportFormat format = FormatFromArgs(a);
  CheckOutputs({a.output}, {a.material});
  const Material material = ReadMaterialJson(a.material);
  WriteOutput(a.output, ExportText(format, material, a.name));
  // ExportText keeps its conversion to itself; the summary converts again
  // (deterministic, so the numbers are the file's).
  Log("export", Summary(a, format, ConvertMaterial(material, TargetFor(format))));
  return kExitOk;
}

void AddOptions(CLI::App* sub, ExportArgs* args) {
  sub->add_option("material", args->material, "Material JSON (from ctfit fit)")->required();
  sub->add_option("--to",
                  args->to,
                  "gltf, mitsuba, materialx or blender (default: from -o's extension, .gltf, "
                  ".xml, .mtlx or .py)")
      ->transform(CLI::IsMember({"gltf", "mitsuba", "materialx", "blender"}, CLI::ignore_case));
  sub->add_option("-o,--output", args->output, "File to write (default: stdout)");
  sub->add_option("--name", args->name, "Material name in the exported file")
      ->capture_default_str();
}

}  // namespace

std::function<int()> SetupExportCommand(CLI::App& app) {
  return Subcommand<ExportArgs>(
      app, "export", "Write a fitted material for another renderer", AddOptions, Run);
}

}  // namespace ctfit::cli
