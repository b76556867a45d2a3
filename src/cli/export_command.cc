// `ctfit export` and `ctfit preview`: taking a fitted material elsewhere, and
// looking at it.
#include "export_command.h"

#include <cstdio>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli_common.h"
#include "ctfit/detect/sphere_detector.h"
#include "ctfit/export/writers.h"
#include "ctfit/image/image_io.h"
#include "ctfit/image/tone_map.h"
#include "ctfit/material/material_json.h"
#include "ctfit/render/render_sphere.h"
#include "ctfit/util/atomic_file.h"
#include "ctfit/util/parse.h"
#include "sphere_choice.h"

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

struct PreviewArgs {
  std::string material;
  std::string output;
  std::string light;
  int size = 256;
  std::string beside;
};

// The circle and light of the fit's first input, if the JSON has them.
bool FirstInput(const std::string& path, Circle* circle, Eigen::Vector3d* light) {
  std::ifstream in(path);
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.contains("inputs") || !j["inputs"].is_array() || j["inputs"].empty())
    return false;
  const auto& first = j["inputs"][0];
  try {
    const auto& s = first.at("sphere");
    *circle = {s.at("cx").get<double>(), s.at("cy").get<double>(), s.at("radius").get<double>()};
    const auto& l = first.at("light");
    *light = {l.at(0).get<double>(), l.at(1).get<double>(), l.at(2).get<double>()};
    circle->Check();
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

int RunPreview(const PreviewArgs& a) {
  CheckOutputPath(a.output);
  std::vector<std::string> inputs = {a.material};
  if (!a.beside.empty()) inputs.push_back(a.beside);
  CheckOutputIsNotAnInput(a.output, inputs);
  EncodingForPath(a.output, {});
  const Material material = ReadMaterialJson(a.material);
  RenderOptions options;
  options.width = options.height = a.size;
  options.circle = {a.size / 2.0, a.size / 2.0, 0.4 * a.size};
  if (!a.light.empty()) options.light = ParseVector3(a.light, "--light");
  if (a.beside.empty()) {
    const Image render = RenderSphere(material, options);
    WriteDisplayImage(
        a.output, render.width, render.height, ToneMapToSrgb8(render, AutoExposureWhite(render)));
    Log("preview", "wrote " + a.output);
    return kExitOk;
  }
  // Beside a photograph: the render at the photograph's size, of its sphere
  // under its light (from the fit's JSON, else detected and --light), both
  // shown with the photograph's exposure.
  const Image photo = ReadImage(a.beside);
  options.width = photo.width;
  options.height = photo.height;
  Circle circle;
  Eigen::Vector3d light;
  if (FirstInput(a.material, &circle, &light)) {
    options.circle = circle;
    if (a.light.empty()) options.light = light;
  } else {
    options.circle =
        ChooseSphere({}, {a.beside}, {std::make_shared<Image>(photo)}, "preview").circle;
  }
  const Image render = RenderSphere(material, options);
  const double white = AutoExposureWhite(photo);
  const std::vector<uint8_t> left = ToneMapToSrgb8(photo, white),
                             right = ToneMapToSrgb8(render, white);
  const int w = photo.width, h = photo.height, gap = 4;
  std::vector<uint8_t> both(size_t(2 * w + gap) * h * 3, 255);
  for (int row = 0; row < h; ++row) {
    std::copy_n(&left[size_t(row) * w * 3], size_t(w) * 3, &both[size_t(row) * (2 * w + gap) * 3]);
    std::copy_n(&right[size_t(row) * w * 3],
                size_t(w) * 3,
                &both[(size_t(row) * (2 * w + gap) + w + gap) * 3]);
  }
  WriteDisplayImage(a.output, 2 * w + gap, h, both);
  Log("preview",
      "wrote " + a.output + " (left: " + a.beside + ", right: the fitted material, same exposure)");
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

std::function<int()> SetupPreviewCommand(CLI::App& app) {
  auto args = std::make_shared<PreviewArgs>();
  CLI::App* sub =
      app.add_subcommand("preview", "Render a fitted material on a sphere (beside a photo)");
  sub->add_option("material", args->material, "Material JSON")->required();
  sub->add_option("-o,--output", args->output, "Picture to write (.png)")->required();
  sub->add_option(
      "--light", args->light, "Direction toward the light X,Y,Z (default 0.3,0.4,1, or the fit's)");
  sub->add_option("--size", args->size, "Image size in pixels")
      ->capture_default_str()
      ->check(CLI::Range(16, 8192));
  sub->add_option("--beside", args->beside, "Show the render beside this image, at its exposure");
  return [args] { return RunGuarded("preview", [args] { return RunPreview(*args); }); };
}

}  // namespace ctfit::cli
