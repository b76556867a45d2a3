// `ctfit fit`: fits the material of a sphere to one or more images of it.
#include "fit_command.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include "cli_common.h"
#include "ctfit/detect/light_estimate.h"
#include "ctfit/detect/sphere_detector.h"
#include "ctfit/export/export_conversions.h"
#include "ctfit/fit/fit_material.h"
#include "ctfit/fit/fit_result_json.h"
#include "ctfit/fit/fit_summary.h"
#include "ctfit/image/image_io.h"
#include "ctfit/material/conventions.h"
#include "ctfit/report/fit_report.h"
#include "ctfit/util/atomic_file.h"
#include "ctfit/util/parse.h"
#include "ctfit/util/vectors_file.h"
#include "sphere_choice.h"

namespace ctfit::cli {
namespace {

struct FitArgs {
  std::vector<std::string> images;
  std::vector<std::string> lights;
  std::string lights_file;
  std::string intensities_file;
  std::string dataset;
  std::string circle;
  std::string mask;
  int sphere = 0;  // 1-based choice among detected spheres; 0 = the best
  std::string output;
  std::string colorspace = "auto";
  std::string fresnel_angle = "incidence";
  std::vector<std::string> fix;
  int max_iterations = 200;
  int threads = 0;
  bool quiet = false;
  std::string report;
  bool fit_light = false;
  bool colored_specular = false;
  bool detect_each = false;
  std::string loss = "none";
  double loss_scale = 0.02;
  double saturation = 0.0;  // 0: the format's maximum only
  bool full_resolution = false;
  double eta_prior = 1.5;
  bool free_eta = false;
  double light_sigma_deg = FitOptions{}.light_sigma_deg;
  double circle_sigma_px = -1.0;  // < 0: the detection's or mask's own
  std::string pixel_footprint = "area";
  int64_t max_pixels = ReadOptions{}.max_pixels;
};

// The images, lights and intensities a fit takes, from the options or a
// DiLiGenT-layout folder.
struct Capture {
  std::vector<std::string> images;
  std::vector<Eigen::Vector3d> lights;
  std::vector<Eigen::Vector3d> intensities;  // empty: all 1
  std::string mask;
};

Capture GatherCapture(const FitArgs& a) {
  Capture c;
  c.images = a.images;
  c.mask = a.mask;
  std::string lights_file = a.lights_file, intensities_file = a.intensities_file;
  if (!a.dataset.empty()) {
    if (!c.images.empty())
      throw UsageError("--dataset " + a.dataset + ": give images or a dataset, not both");
    const std::filesystem::path dir(a.dataset);
    for (const std::string& name : ReadLines((dir / "filenames.txt").string()))
      c.images.push_back((dir / name).string());
    if (lights_file.empty()) lights_file = (dir / "light_directions.txt").string();
    if (intensities_file.empty() && std::filesystem::exists(dir / "light_intensities.txt")) {
      intensities_file = (dir / "light_intensities.txt").string();
    }
    if (c.mask.empty() && a.circle.empty() && std::filesystem::exists(dir / "mask.png"))
      c.mask = (dir / "mask.png").string();
  }
  if (c.images.empty()) throw UsageError("no images: give image files or --dataset DIR");
  if (!lights_file.empty() && !a.lights.empty())
    throw UsageError("--light and --lights: give one of them");
  if (!lights_file.empty()) {
    c.lights = ReadVectorsFile(lights_file);
    if (c.lights.size() != c.images.size()) {
      throw std::runtime_error(lights_file + ": " + std::to_string(c.lights.size()) +
                               " light directions for " + std::to_string(c.images.size()) +
                               " images");
    }
  } else if (!a.lights.empty() || !a.fit_light) {
    if (a.lights.empty())
      throw UsageError("--light X,Y,Z (or --lights FILE, or --fit-light) is required");
    if (a.lights.size() != 1 && a.lights.size() != c.images.size()) {
      throw UsageError("--light: give one direction for all images or one per image (" +
                       std::to_string(c.images.size()) + " images, " +
                       std::to_string(a.lights.size()) + " lights)");
    }
    for (const std::string& l : a.lights) c.lights.push_back(ParseVector3(l, "--light"));
    if (c.lights.size() == 1) c.lights.resize(c.images.size(), c.lights[0]);
  }
  for (size_t k = 0; k < c.lights.size(); ++k) {
    const std::string what =
        lights_file.empty() ? "--light" : lights_file + ": light " + std::to_string(k + 1);
    NormalizedDirection(c.lights[k], what.c_str());
    if (c.lights[k].head<2>().norm() < 1e-12 && c.lights[k].z() < 0) {
      throw UsageError(what +
                       " points straight away from the camera; nothing it lights is visible");
    }
  }
  if (!intensities_file.empty()) {
    c.intensities = ReadVectorsFile(intensities_file);
    if (c.intensities.size() != c.images.size()) {
      throw std::runtime_error(intensities_file + ": " + std::to_string(c.intensities.size()) +
                               " intensities for " + std::to_string(c.images.size()) + " images");
    }
    for (size_t k = 0; k < c.intensities.size(); ++k) {
      if (!(c.intensities[k].array() > 0).all()) {
        throw std::runtime_error(intensities_file + ": intensity " + std::to_string(k + 1) +
                                 " is not positive");
      }
    }
  }
  return c;
}

// "--fix eta=1.5", "--fix kd=0.5,0.3,0.2", "--fix kd_r=0.5"; with
// --colored-specular also "--fix ks=0.9,0.6,0.4" and "--fix ks_g=0.6" (and
// "--fix ks=0.5" holds all three channels).
void ApplyFix(const std::string& text, bool colored_specular, FixedParameters* fixed) {
  const size_t eq = text.find('=');
  if (eq == std::string::npos) {
    throw UsageError("--fix " + text + ": expected NAME=VALUE (e.g. eta=1.5)");
  }
  const std::string name = text.substr(0, eq);
  const std::string value = text.substr(eq + 1);
  const bool per_channel_ks = name == "ks_r" || name == "ks_g" || name == "ks_b" ||
                              (name == "ks" && value.find(',') != std::string::npos);
  if (per_channel_ks && !colored_specular) {
    throw UsageError("--fix " + text +
                     ": ks per channel needs --colored-specular (or fix the scalar ks)");
  }
  if (name == "kd" || name == "ambient" || (name == "ks" && colored_specular)) {
    const Eigen::Vector3d rgb = ParseRgb(value, "--fix " + name);
    const int first = name == "kd" ? kParamKdR : name == "ks" ? kParamKs : kParamAmbientR;
    for (int c = 0; c < 3; ++c) (*fixed)[first + c] = rgb[c];
    return;
  }
  const auto index = MaterialParameterFromName(name);
  if (!index) {
    throw UsageError("--fix " + text + ": unknown parameter '" + name +
                     "' (m, eta, ks, kd, kd_r, kd_g, kd_b, ambient, ambient_r, ...)");
  }
  (*fixed)[*index] = ParseNumber(value, "--fix " + name);
}

// Pixels with any channel at or above `level` (linear, as decoded) are
// treated as clipped: for sensors that clip below the format's maximum.
void MarkSaturatedAbove(double level, Image* image) {
  for (size_t i = 0; i < image->saturated.size(); ++i) {
    const float* p = &image->rgb[3 * i];
    if (p[0] >= level || p[1] >= level || p[2] >= level) image->saturated[i] = 1;
  }
}

// One line on the fitted lights: their uncertainty and, where directions
// were given, how far the fit moved from them.
std::string LightsSummary(const std::vector<Observation>& observations, const FitResult& r) {
  std::vector<double> angles;
  for (size_t k = 0; k < observations.size() && k < r.lights.size(); ++k) {
    if (observations[k].given_light)
      angles.push_back(AngleBetweenDegrees(r.lights[k], *observations[k].given_light));
  }
  std::vector<double> sigmas = r.light_sigma_deg;
  auto median = [](std::vector<double> v) {
    if (v.empty()) return 0.0;
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  char line[256];
  std::snprintf(line,
                sizeof(line),
                "%zu lights fitted, median sigma %.3g deg",
                observations.size(),
                median(sigmas));
  std::string out = line;
  if (!angles.empty()) {
    std::snprintf(line,
                  sizeof(line),
                  "; to the given directions: median %.3g deg, max %.3g deg",
                  median(angles),
                  *std::max_element(angles.begin(), angles.end()));
    out += line;
  }
  return out;
}

int Run(const FitArgs& a) {
  // Options first: a usage error must not wait for image decoding.
  FitOptions options;
  options.fresnel_angle = ParseFresnelAngle(a.fresnel_angle);
  options.max_iterations = a.max_iterations;
  options.num_threads = a.threads;
  options.colored_specular = a.colored_specular;
  for (const std::string& f : a.fix) ApplyFix(f, a.colored_specular, &options.fixed);
  options.fit_light = a.fit_light;
  if (a.full_resolution) options.selection.max_full_resolution_pixels = 0;
  options.selection.footprint = ParsePixelFootprint(a.pixel_footprint);
  options.loss.kind = ParseLossKind(a.loss);
  options.loss.scale = a.loss_scale;
  options.eta_prior = a.eta_prior;
  options.free_eta = a.free_eta;
  options.light_sigma_deg = a.light_sigma_deg;
  if (a.free_eta && options.fixed[kParamEta])
    throw UsageError("--free-eta and --fix eta: give one of them");
  options.Check();
  if (!a.quiet) options.progress = [](const std::string& line) { Log("fit", line); };
  const Capture capture = GatherCapture(a);
  if (!a.output.empty()) CheckOutputPath(a.output);
  if (!a.report.empty()) CheckOutputPath(a.report);
  if (!a.output.empty()) {
    std::vector<std::string> inputs = capture.images;
    if (!capture.mask.empty()) inputs.push_back(capture.mask);
    CheckOutputIsNotAnInput(a.output, inputs);
    if (!a.report.empty()) CheckOutputIsNotAnInput(a.report, inputs);
  }
  if (!a.report.empty())
    EncodingForPath(a.report, {});  // a bad extension fails now, not after the fit

  ReadOptions read;
  read.colorspace = ParseColorspace(a.colorspace);
  read.max_pixels = a.max_pixels;
  std::vector<std::shared_ptr<Image>> images;
  for (const std::string& path : capture.images)
    images.push_back(std::make_shared<Image>(ReadImage(path, read)));
  for (size_t k = 1; k < images.size(); ++k) {
    if (images[k]->width != images[0]->width || images[k]->height != images[0]->height) {
      throw std::runtime_error(capture.images[k] + ": is " + std::to_string(images[k]->width) +
                               "x" + std::to_string(images[k]->height) + ", the first image " +
                               std::to_string(images[0]->width) + "x" +
                               std::to_string(images[0]->height) + " (one camera, one sphere)");
    }
  }
  if (a.saturation > 0) {
    for (const auto& image : images) MarkSaturatedAbove(a.saturation, image.get());
  }
  // A mask gives the circle (unless --circle does) and keeps its zero area
  // out of the fit (labels, supports, dust); read once for both.
  std::shared_ptr<const Image> mask_image;
  if (!capture.mask.empty()) mask_image = std::make_shared<Image>(ReadMaskImage(capture.mask));
  const std::vector<DetectedSphere> circles = ChooseSpheres(
      {a.circle, capture.mask, a.sphere, mask_image}, capture.images, images, "fit", a.detect_each);
  std::shared_ptr<const std::vector<uint8_t>> use;
  if (mask_image) {
    const Image& m = *mask_image;
    if (m.width != images[0]->width || m.height != images[0]->height) {
      throw std::runtime_error(capture.mask + ": mask is " + std::to_string(m.width) + "x" +
                               std::to_string(m.height) + ", the images " +
                               std::to_string(images[0]->width) + "x" +
                               std::to_string(images[0]->height));
    }
    auto bytes = std::make_shared<std::vector<uint8_t>>(size_t(m.width) * m.height);
    for (size_t i = 0; i < bytes->size(); ++i) (*bytes)[i] = m.rgb[3 * i] > 0.5f ? 1 : 0;
    use = bytes;
  }
  std::vector<Observation> observations;
  for (size_t k = 0; k < images.size(); ++k) {
    Observation o;
    o.image = images[k];
    o.sphere = circles[k].circle;
    o.sphere_covariance =
        a.circle_sigma_px >= 0
            ? Eigen::Matrix3d(Eigen::Matrix3d::Identity() * (a.circle_sigma_px * a.circle_sigma_px))
            : circles[k].circle_covariance;
    o.mask = use;
    if (a.fit_light) {
      // Start from the picture itself; a given direction is only compared.
      const LightEstimate start = EstimateLightDirection(*images[k], circles[k].circle);
      o.light = start.direction;
      o.light_source = start.source;
      if (!capture.lights.empty()) o.given_light = capture.lights[k].normalized();
    } else {
      o.light = capture.lights[k];
    }
    if (!capture.intensities.empty()) o.intensity = capture.intensities[k];
    o.label = capture.images[k];
    observations.push_back(std::move(o));
  }

  FitResult result;
  try {
    result = FitMaterial(observations, options);
  } catch (const NoSignalError& e) {
    throw FitFailure(capture.images.front() + ": " + e.what());
  } catch (const std::invalid_argument& e) {
    // No pixels etc.: the input does not allow a fit.
    throw FitFailure(capture.images.front() + ": " + e.what());
  }
  if (!result.usable) {
    throw FitFailure(capture.images.front() + ": the fit did not converge to a usable result (" +
                     result.termination + ")");
  }
  if (a.fit_light) Log("fit", LightsSummary(observations, result));
  std::string text;
  try {
    text = FitResultJson(result, observations, options, ConvertForExports(result.material));
  } catch (const std::runtime_error& e) {
    throw FitFailure(capture.images.front() + ": " + e.what());
  }
  if (a.output.empty()) {
    std::cout << text;
  } else {
    WriteTextFileAtomically(a.output, text);
  }
  if (!a.report.empty()) {
    // The report shows the fit: with the lights it found.
    WriteFitReport(
        a.report, ObservationsWithLights(observations, result.lights), result, options.selection);
    Log("fit", "report: " + a.report);
  }
  Log("fit", FitSummary(result));
  for (const std::string& w : result.warnings) Log("fit", "warning: " + w);
  if (!result.converged) {
    // The JSON is written whole, marked "converged": false, for diagnosis;
    // the exit code says there is no fit.
    throw FitFailure(capture.images.front() + ": the fit did not converge within " +
                     std::to_string(options.max_iterations) + " iterations (" + result.termination +
                     "); its JSON says \"converged\": false");
  }
  return kExitOk;
}

}  // namespace

std::function<int()> SetupFitCommand(CLI::App& app) {
  auto args = std::make_shared<FitArgs>();
  CLI::App* sub =
      app.add_subcommand("fit", "Fit the Cook-Torrance material of a sphere to its image(s)");
  sub->add_option("images", args->images, "Image(s) of the sphere, one camera");
  sub->add_option("--light",
                  args->lights,
                  "Direction toward the light X,Y,Z, camera frame (once, or once per image)");
  sub->add_option(
      "--lights", args->lights_file, "File of light directions, one 'x y z' line per image");
  sub->add_option(
      "--intensities",
      args->intensities_file,
      "File of light RGB intensities, one 'r g b' line per image (images are divided by them)");
  sub->add_option("--dataset",
                  args->dataset,
                  "DiLiGenT-layout folder: filenames.txt, light_directions.txt, "
                  "light_intensities.txt, mask.png");
  sub->add_option(
      "--circle", args->circle, "Sphere in the image CX,CY,R in pixels (default: detected)");
  sub->add_option(
      "--mask",
      args->mask,
      "Mask image: the sphere's circle from its boundary, and only pixels > 0.5 in it are used");
  sub->add_option(
         "--sphere", args->sphere, "Fit the K-th detected sphere (1 = best; see ctfit detect)")
      ->check(CLI::PositiveNumber);
  sub->add_option("-o,--output", args->output, "Material JSON to write (default: stdout)");
  sub->add_option(
         "--colorspace", args->colorspace, "auto (8-bit sRGB, 16-bit/float linear), srgb or linear")
      ->capture_default_str()
      ->check(CLI::IsMember({"auto", "srgb", "linear"}));
  sub->add_option("--fresnel-angle", args->fresnel_angle, "incidence (c = n.l) or half (c = v.h)")
      ->capture_default_str()
      ->check(CLI::IsMember({"incidence", "half"}));
  sub->add_option(
      "--fix", args->fix, "Hold a parameter: NAME=VALUE (m, eta, ks, kd, ambient, kd_r, ...)");
  sub->add_option("--max-iterations", args->max_iterations, "Optimiser iterations at most")
      ->capture_default_str()
      ->check(CLI::Range(0, 100000));
  sub->add_option("--threads", args->threads, "Threads (0 = all cores)")
      ->capture_default_str()
      ->check(CLI::Range(0, 256));
  sub->add_flag("-q,--quiet", args->quiet, "No progress lines");
  sub->add_flag(
      "--fit-light",
      args->fit_light,
      "Fit each image's light direction with the material, starting from the highlight and shading "
      "(given directions are then only compared)");
  sub->add_flag("--colored-specular",
                args->colored_specular,
                "Fit ks per color channel (metals: gold, copper); default one ks for all channels");
  sub->add_flag(
      "--detect-each",
      args->detect_each,
      "Detect the sphere in each image (the camera or sphere moved); default: one circle for all");
  sub->add_option("--loss", args->loss, "Robust loss per pixel residual: none, huber or cauchy")
      ->capture_default_str()
      ->check(CLI::IsMember({"none", "huber", "cauchy"}));
  sub->add_option("--loss-scale",
                  args->loss_scale,
                  "Residual size (linear, per unit light intensity) where the robust loss sets in")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  sub->add_option("--saturation",
                  args->saturation,
                  "Also treat pixels with any channel >= this linear value as clipped (default: "
                  "the format's maximum)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--max-pixels",
                  args->max_pixels,
                  "Refuse images with more pixels than this, before allocating them")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  sub->add_flag(
      "--full-resolution",
      args->full_resolution,
      "Never average smooth pixels in blocks (done above 1M pixels to bound the fit's time)");
  sub->add_option("--eta-prior",
                  args->eta_prior,
                  "Where the pixels do not determine eta, hold it here and report ks*F, the "
                  "specular reflectance "
                  "they do determine")
      ->capture_default_str();
  sub->add_flag(
      "--free-eta",
      args->free_eta,
      "Fit eta even where the pixels do not determine it (its sigma then says how poorly)");
  sub->add_option("--light-sigma",
                  args->light_sigma_deg,
                  "Uncertainty of given light directions, degrees (RMS angle); enters the "
                  "parameters' sigmas")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 90.0));
  sub->add_option(
         "--circle-sigma",
         args->circle_sigma_px,
         "Uncertainty of the circle, px per coordinate (default: the detection's or mask's own; 0 "
         "with --circle)")
      ->check(CLI::Range(0.0, 1000.0));
  sub->add_option("--pixel-footprint",
                  args->pixel_footprint,
                  "area: pixels integrate light over their square (cameras, supersampled renders); "
                  "point: pixels sample their centre (renders with one sample per pixel)")
      ->capture_default_str()
      ->check(CLI::IsMember({"area", "point"}));
  sub->add_option(
      "--report",
      args->report,
      "Write a picture of the fit: input, fitted, residual, used pixels, highlight profile (.png)");
  return [args] { return RunGuarded("fit", [args] { return Run(*args); }); };
}

}  // namespace ctfit::cli
