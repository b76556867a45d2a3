// `ctfit preview`: renders a fitted material on a sphere, alone or beside the
// photograph it was fitted to, for a person to compare.
#include "preview_command.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <tuple>

#include "cli_common.h"
#include "ctfit/app/sphere_choice.h"
#include "ctfit/fit/fit_result_json.h"
#include "ctfit/image/image_io.h"
#include "ctfit/image/tone_map.h"
#include "ctfit/material/material_json.h"
#include "ctfit/render/compose.h"
#include "ctfit/render/render_sphere.h"
#include "ctfit/util/atomic_file.h"
#include "ctfit/util/parse.h"

namespace ctfit::cli {
namespace {

struct PreviewArgs {
  std::string material;
  std::string output;
  std::string light;
  std::string size = "256";
  std::string beside;
};

void WriteDisplay(const std::string& path, const DisplayImage& picture) {
  WriteDisplayImage(path, picture.width, picture.height, picture.rgb);
}

// The light's intensity for the photograph at `photo_path` in the fit's JSON
// (the input of that filename, else the first); 1 where there is none. The
// fit divided each picture by it, so a render of the material is the photo
// divided by it too.
Eigen::Vector3d PhotoIntensity(const std::string& material_path, const std::string& photo_path) {
  std::ifstream in(material_path);
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.contains("inputs") || !j["inputs"].is_array() || j["inputs"].empty())
    return Eigen::Vector3d::Ones();
  const std::string name = std::filesystem::path(photo_path).filename().string();
  const nlohmann::json* chosen = &j["inputs"][0];
  for (const nlohmann::json& input : j["inputs"]) {
    if (input.is_object() && input.value("path", "") != "" &&
        std::filesystem::path(input.value("path", "")).filename() == name) {
      chosen = &input;
      break;
    }
  }
  try {
    const auto& i = chosen->at("intensity");
    const Eigen::Vector3d intensity(
        i.at(0).get<double>(), i.at(1).get<double>(), i.at(2).get<double>());
    if ((intensity.array() > 0).all() && intensity.allFinite()) return intensity;
  } catch (const std::exception&) {
  }
  return Eigen::Vector3d::Ones();
}

// The render at the photograph's size, of its sphere under its light (from
// the fit's JSON, else detected and --light), beside it; both shown with the
// photograph's exposure.
DisplayImage BesidePhoto(const PreviewArgs& a, const Material& material, RenderOptions options) {
  const Image photo = ReadImage(a.beside);
  options.width = photo.width;
  options.height = photo.height;
  if (const auto first = ReadFirstFitInput(a.material)) {
    options.circle = first->sphere;
    if (a.light.empty()) options.light = first->light;
  } else {
    options.circle =
        ChooseSphere({}, {a.beside}, {std::make_shared<Image>(photo)}, LogFor("preview")).circle;
  }
  // Like for like: the render under the photograph's light intensity.
  Image render = RenderSphere(material, options);
  const Eigen::Vector3d intensity = PhotoIntensity(a.material, a.beside);
  for (size_t i = 0; i < render.rgb.size(); ++i) render.rgb[i] *= float(intensity[int(i % 3)]);
  const double white = AutoExposureWhite(photo);
  return SideBySide({ToDisplay(photo, white), ToDisplay(render, white)});
}

int Run(const PreviewArgs& a) {
  std::vector<std::string> inputs = {a.material};
  if (!a.beside.empty()) inputs.push_back(a.beside);
  CheckOutputs({a.output}, inputs);
  EncodingForPath(a.output, {});
  const Material material = ReadMaterialJson(a.material);
  RenderOptions options;
  std::tie(options.width, options.height) = ParseImageSize(a.size, "--size");
  options.circle = {
      options.width / 2.0, options.height / 2.0, 0.4 * std::min(options.width, options.height)};
  if (!a.light.empty()) options.light = ParseVector3(a.light, "--light");
  if (a.beside.empty()) {
    const Image render = RenderSphere(material, options);
    WriteDisplay(a.output, ToDisplay(render, AutoExposureWhite(render)));
    Log("preview", "wrote " + a.output);
    return kExitOk;
  }
  WriteDisplay(a.output, BesidePhoto(a, material, options));
  Log("preview",
      "wrote " + a.output + " (left: " + a.beside + ", right: the fitted material, same exposure)");
  return kExitOk;
}

void AddOptions(CLI::App* sub, PreviewArgs* args) {
  sub->add_option("material", args->material, "Material JSON")->required();
  sub->add_option("-o,--output", args->output, "Picture to write (.png)")->required();
  sub->add_option(
      "--light", args->light, "Direction toward the light X,Y,Z (default 0.3,0.4,1, or the fit's)");
  sub->add_option("--size", args->size, "Image size W or WxH in pixels (without --beside)")
      ->capture_default_str();
  sub->add_option("--beside", args->beside, "Show the render beside this image, at its exposure");
}

}  // namespace

std::function<int()> SetupPreviewCommand(CLI::App& app) {
  return Subcommand<PreviewArgs>(
      app, "preview", "Render a fitted material on a sphere (beside a photo)", AddOptions, Run);
}

}  // namespace ctfit::cli
