// `ctfit export`: a fitted material in another renderer's format, with a
// line on how closely that renderer's model matches ctfit's.
#include "export_command.h"

#include <cstdio>
#include <filesystem>

#include "cli_common.h"
#include "ctfit/export/writers.h"
#include "ctfit/fit/fit_result_json.h"
#include "ctfit/material/material_json.h"
#include "ctfit/util/parse.h"

namespace ctfit::cli {
namespace {

struct ExportArgs {
  std::string material;
  std::string to;
  std::string output;
  std::string name = "ctfit_material";
  double albedo_scale = 0.0;
};

// The scale (conversion.h) in words: what the user must do to see the fit.
std::string ScaleText(const TargetParameters& p) {
  if (p.scale == 1.0) return "scale 1";
  char text[200];
  std::snprintf(text,
                sizeof(text),
                "all reflectances divided by %.4g%s (a light %.4g times as bright matches the fit)",
                p.scale,
                p.scale_by_hand ? " (--albedo-scale)" : ", which brings the largest to 1",
                p.scale);
  return text;
}

std::string Summary(const ExportArgs& a, ExportFormat format, const TargetParameters& p) {
  char line[600];
  std::snprintf(
      line,
      sizeof(line),
      "%s%s: alpha %.4g (roughness %.4g), ior %.4g, specular %.4g, albedo (%.3g, %.3g, %.3g); "
      "relative mismatch %.3g of the sphere's pictures under %d light%s%s; %s",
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
      p.mismatch_lights,
      p.mismatch_lights == 1 ? "" : "s",
      p.exact_factors_kept ? " (the exact factors: they matched better than the fit)" : "",
      ScaleText(p).c_str());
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
  ConversionOptions options;
  options.lights = ReadMaterialLights(a.material);
  options.scale = a.albedo_scale;
  TargetParameters p;
  try {
    p = ConvertMaterial(material, TargetFor(format), options);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  WriteOutput(a.output, ExportText(format, material, a.name, options));
  // ExportText keeps its conversion to itself; the summary's is the same
  // (deterministic, so the numbers are the file's).
  Log("export", Summary(a, format, p));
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
  sub->add_option("--albedo-scale",
                  args->albedo_scale,
                  "Divide every reflectance by S (one for all channels) instead of the automatic "
                  "scale, which brings the largest input to 1; S must leave them all at most 1")
      ->check(CLI::PositiveNumber);
}

}  // namespace

std::function<int()> SetupExportCommand(CLI::App& app) {
  return Subcommand<ExportArgs>(
      app, "export", "Write a fitted material for another renderer", AddOptions, Run);
}

}  // namespace ctfit::cli
