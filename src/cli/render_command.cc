// `ctfit render`: renders a sphere of a material, for tests, demos and checks.
#include "render_command.h"

#include <filesystem>
#include <optional>

#include "cli_common.h"
#include "ctfit/image/image_io.h"
#include "ctfit/material/conventions.h"
#include "ctfit/material/material_json.h"
#include "ctfit/render/render_sphere.h"
#include "ctfit/render/render_truth_json.h"
#include "ctfit/util/atomic_file.h"
#include "ctfit/util/parse.h"

namespace ctfit::cli {
namespace {

struct RenderArgs {
  std::string output;
  std::string material_path;
  std::optional<double> m, eta;
  std::string ks;  // one number, or r,g,b for a colored specular (metal)
  std::string kd, ambient;
  std::string light = "0.3,0.4,1";
  std::string size = "256";
  std::string circle;
  std::string fresnel_angle;
  double noise = 0.0;
  uint64_t seed = 1;
  std::string background = "0";
  std::string backdrop = "flat";
  int bit_depth = 0;
  int supersample = 4;
};

// "out/sphere.png" -> "out/sphere.truth.json"
std::string TruthPath(const std::string& image_path) {
  std::filesystem::path p(image_path);
  return (p.parent_path() / (p.stem().string() + ".truth.json")).string();
}

// --material, with the parameters given beside it taking precedence.
Material MaterialFromArgs(const RenderArgs& a) {
  Material material;
  if (!a.material_path.empty()) {
    material = ReadMaterialJson(a.material_path);
  } else if (!a.m || !a.eta || a.ks.empty() || a.kd.empty()) {
    throw UsageError("--m, --eta, --ks and --kd are required unless --material is given");
  }
  if (a.m) material.m = *a.m;
  if (a.eta) material.eta = *a.eta;
  if (!a.ks.empty()) {
    material.ks = ParseRgb(a.ks, "--ks");
    material.colored_specular = a.ks.find(',') != std::string::npos;
  }
  if (!a.kd.empty()) material.kd = ParseRgb(a.kd, "--kd");
  if (!a.ambient.empty()) material.ambient = ParseRgb(a.ambient, "--ambient");
  if (!a.fresnel_angle.empty()) material.fresnel_angle = ParseFresnelAngle(a.fresnel_angle);
  try {
    material.Check();
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("material: ") + e.what());
  }
  return material;
}

RenderOptions SceneFromArgs(const RenderArgs& a) {
  RenderOptions options;
  std::tie(options.width, options.height) = ParseImageSize(a.size, "--size");
  if (a.circle.empty()) {
    options.circle = {
        options.width / 2.0, options.height / 2.0, 0.4 * std::min(options.width, options.height)};
  } else {
    const auto c = ParseNumbers(a.circle, 3, "--circle");
    options.circle = {c[0], c[1], c[2]};
  }
  options.light = ParseVector3(a.light, "--light");
  options.light = NormalizedDirection(options.light, "--light");
  options.background = ParseRgb(a.background, "--background");
  options.backdrop = ParseBackdrop(a.backdrop);
  options.noise_sigma = a.noise;
  options.seed = a.seed;
  options.supersamples = a.supersample;
  options.Check();
  return options;
}

// Pixels with a channel above 1, which an integer file clips.
size_t ClippedPixels(const Image& image) {
  size_t clipped = 0;
  for (size_t i = 0; i + 2 < image.rgb.size(); i += 3) {
    if (image.rgb[i] > 1.0f || image.rgb[i + 1] > 1.0f || image.rgb[i + 2] > 1.0f) ++clipped;
  }
  return clipped;
}

// What the picture will not show: a light from behind the sphere (fit
// refuses one from straight behind), values an 8- or 16-bit file clips.
void WarnAboutTheRender(const RenderOptions& options,
                        const OutputEncoding& encoding,
                        const Image& image) {
  const Eigen::Vector3d& l = options.light;
  if (l.head<2>().norm() < 1e-12 && l.z() < 0) {
    Warn("render",
         "--light points straight away from the camera: the lit half is hidden and the "
         "sphere is black (fit refuses this light)");
  } else if (l.z() < 0) {
    Warn("render", "--light is behind the sphere (z < 0): only a crescent at the rim is lit");
  }
  const bool integer =
      encoding.format == PixelFormat::kUint8 || encoding.format == PixelFormat::kUint16;
  const size_t clipped = integer ? ClippedPixels(image) : 0;
  if (clipped > 0) {
    Warn("render",
         std::to_string(clipped) + " pixels have a channel above 1, clipped in the " +
             PixelFormatName(encoding.format) + " file (write .exr to keep them)");
  }
}

int Run(const RenderArgs& a) {
  const Material material = MaterialFromArgs(a);
  const RenderOptions options = SceneFromArgs(a);
  WriteOptions write;
  write.bit_depth = a.bit_depth;
  const OutputEncoding encoding = EncodingForPath(a.output, write);
  std::vector<std::string> inputs;
  if (!a.material_path.empty()) inputs.push_back(a.material_path);
  const std::string truth_path = TruthPath(a.output);
  CheckOutputs({a.output, truth_path}, inputs);

  const Image image = RenderSphere(material, options);
  const std::string encoding_name =
      std::string(PixelFormatName(encoding.format)) + (encoding.srgb ? " sRGB-encoded" : " linear");
  // Truth first into a temporary, then the image, then publish both: a failure
  // anywhere leaves neither.
  TemporaryFile truth(truth_path);
  WriteTextFileAtomically(truth.path(),
                          RenderTruthJson(material, options, a.output, encoding_name));
  WriteImage(a.output, image, write);
  truth.Commit();
  Log("render",
      "wrote " + a.output + " (" + std::to_string(options.width) + "x" +
          std::to_string(options.height) + ", " + encoding_name + ") and " + truth_path);
  WarnAboutTheRender(options, encoding, image);
  return kExitOk;
}

void AddOptions(CLI::App* sub, RenderArgs* args) {
  sub->add_option("-o,--output",
                  args->output,
                  "Output image: .exr/.hdr/.tif float linear, .png/.jpg 8-bit sRGB")
      ->required();
  sub->add_option("--material", args->material_path, "Take the material from a ctfit JSON");
  sub->add_option("--m", args->m, "RMS slope m (roughness)");
  sub->add_option("--eta", args->eta, "Relative refractive index eta (> 1)");
  sub->add_option(
      "--ks", args->ks, "Specular weight ks: one number, or R,G,B (a metal's colored highlight)");
  sub->add_option("--kd", args->kd, "Diffuse weight R,G,B (or one value for all)");
  sub->add_option("--ambient", args->ambient, "Ambient term R,G,B (default 0)");
  sub->add_option("--light", args->light, "Direction toward the light X,Y,Z (camera frame)")
      ->capture_default_str();
  sub->add_option("--size", args->size, "Image size W or WxH in pixels")->capture_default_str();
  sub->add_option(
      "--circle", args->circle, "Sphere CX,CY,R in pixels (default centred, R = 0.4 min(W,H))");
  sub->add_option(
         "--fresnel-angle", args->fresnel_angle, "incidence (c = n.l, default) or half (c = v.h)")
      ->check(CLI::IsMember({"incidence", "half"}));
  sub->add_option("--noise", args->noise, "Gaussian noise sigma, linear units")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--seed", args->seed, "Noise seed")->capture_default_str();
  sub->add_option("--background", args->background, "Background R,G,B linear (or one value)")
      ->capture_default_str();
  sub->add_option(
         "--backdrop", args->backdrop, "flat (--background), gradient, noise, bright or floor")
      ->capture_default_str()
      ->check(CLI::IsMember({"flat", "gradient", "noise", "bright", "floor"}));
  sub->add_option("--bit-depth", args->bit_depth, "8 or 16 for .png/.tif (16-bit is linear)")
      ->check(CLI::IsMember({8, 16}));
  sub->add_option(
         "--supersample",
         args->supersample,
         "Samples per pixel side inside the sphere, like a camera pixel's area (1 = pixel centres)")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
}

}  // namespace

std::function<int()> SetupRenderCommand(CLI::App& app) {
  return Subcommand<RenderArgs>(
      app, "render", "Render a sphere of a material (and a truth JSON beside it)", AddOptions, Run);
}

}  // namespace ctfit::cli
