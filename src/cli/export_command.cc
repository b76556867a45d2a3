// `ctfit export`: a fitted material in another renderer's format, with a
// line on how closely that renderer's model matches ctfit's.
#include "export_command.h"

#include <cstdio>
#include <iostream>

#include "cli_common.h"
#include "ctfit/export/writers.h"
#include "ctfit/material/material_json.h"
#include "ctfit/util/atomic_file.h"

namespace ctfit::cli {
namespace {

struct ExportArgs {
  std::string material;
  std::string to;
  std::string output;
  std::string name = "ctfit_material";
};

int RunExport(const ExportArgs& a) {
  const ExportFormat format = ParseExportFormat(a.to);
  if (!a.output.empty()) {
    CheckOutputPath(a.output);
    CheckOutputIsNotAnInput(a.output, {a.material});
  }
  const Material material = ReadMaterialJson(a.material);
  const TargetParameters p = ConvertMaterial(material, TargetFor(format));
  std::string text;
  switch (format) {
    case ExportFormat::kGltf:
      text = GltfDocument(material, p, a.name);
      break;
    case ExportFormat::kMitsuba:
      text = MitsubaXml(material, p, a.name);
      break;
    case ExportFormat::kMaterialX:
      text = MaterialXDocument(material, p, a.name);
      break;
    case ExportFormat::kBlender:
      text = BlenderScript(material, p, a.name);
      break;
  }
  if (a.output.empty()) {
    std::cout << text;
  } else {
    WriteTextFileAtomically(a.output, text);
  }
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
  Log("export", line);
  return kExitOk;
}

}  // namespace

std::function<int()> SetupExportCommand(CLI::App& app) {
  auto args = std::make_shared<ExportArgs>();
  CLI::App* sub = app.add_subcommand("export", "Write a fitted material for another renderer");
  sub->add_option("material", args->material, "Material JSON (from ctfit fit)")->required();
  sub->add_option("--to", args->to, "gltf, mitsuba, materialx or blender")
      ->required()
      ->check(CLI::IsMember({"gltf", "mitsuba", "materialx", "blender"}));
  sub->add_option("-o,--output", args->output, "File to write (default: stdout)");
  sub->add_option("--name", args->name, "Material name in the exported file")
      ->capture_default_str();
  return [args] { return RunGuarded("export", [args] { return RunExport(*args); }); };
}

}  // namespace ctfit::cli
