// `ctfit fit`: fits the material of a sphere to one or more images of it.
#include "fit_command.h"

#include <algorithm>
#include <cstdio>
#include <memory>
#include <optional>

#include "cli_common.h"
#include "ctfit/capture/capture.h"
#include "ctfit/capture/capture_observations.h"
#include "ctfit/export/export_conversions.h"
#include "ctfit/fit/fit_material.h"
#include "ctfit/fit/fit_result_json.h"
#include "ctfit/fit/fit_summary.h"
#include "ctfit/fit/model_choice.h"
#include "ctfit/image/image_io.h"
#include "ctfit/material/conventions.h"
#include "ctfit/report/fit_report.h"
#include "ctfit/util/parse.h"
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
  double min_confidence = kDefaultMinConfidence;  // a detected sphere's, to be used
  std::string output;
  std::string colorspace = "auto";
  std::string model = "cook-torrance";
  std::string fresnel_angle = "incidence";
  std::vector<std::string> fix;
  int max_iterations = 200;
  int threads = 0;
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

// "--fix eta=1.5", "--fix kd=0.5,0.3,0.2", "--fix kd_r=0.5"; with
// --colored-specular also "--fix ks=0.9,0.6,0.4" and "--fix ks_g=0.6" (and
// "--fix ks=0.5" holds all three channels).
void ApplyFix(const std::string& text,
              bool colored_specular,
              ModelKind model,
              FixedParameters* fixed) {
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
  // A group of three slots (kd, ambient, per-channel ks) takes R,G,B.
  std::string names;
  for (const ParameterGroup& g : ParameterGroups(colored_specular, model)) {
    names += (names.empty() ? "" : ", ") + std::string(g.name);
    if (name != g.name || g.slots.size() != 3) continue;
    const Eigen::Vector3d rgb = ParseRgb(value, "--fix " + name);
    for (int c = 0; c < 3; ++c) (*fixed)[size_t(g.slots[size_t(c)])] = rgb[c];
    return;
  }
  const auto index = MaterialParameterFromName(name, model);
  if (!index) {
    throw UsageError("--fix " + text + ": unknown parameter '" + name + "' of the " +
                     ModelKindName(model) + " model (" + names + ", or one channel: " +
                     MaterialParameterName(kParamKdR, colored_specular, model) + ", ...)");
  }
  (*fixed)[*index] = ParseNumber(value, "--fix " + name);
}

// One line on the fitted lights: their uncertainty and, where directions
// were given, how far the fit moved from them.
std::string LightsSummary(const std::vector<Observation>& observations, const FitResult& r) {
  std::vector<double> angles;
  for (size_t k = 0; k < observations.size() && k < r.lights.size(); ++k) {
    if (observations[k].given_light)
      angles.push_back(AngleBetweenDegrees(r.lights[k], *observations[k].given_light));
  }
  char line[256];
  std::snprintf(line,
                sizeof(line),
                "%zu lights fitted, median sigma %.3g deg",
                observations.size(),
                Median(r.light_sigma_deg));
  std::string out = line;
  if (!angles.empty()) {
    std::snprintf(line,
                  sizeof(line),
                  "; to the given directions: median %.3g deg, max %.3g deg",
                  Median(angles),
                  *std::max_element(angles.begin(), angles.end()));
    out += line;
  }
  return out;
}

// Options first: a usage error must not wait for image decoding.
FitOptions FitOptionsFromArgs(const FitArgs& a) {
  FitOptions options;
  options.model = a.model == "auto" ? ModelKind::kCookTorrance : ParseModelKind(a.model);
  options.fresnel_angle = ModelFresnelAngle(options.model, ParseFresnelAngle(a.fresnel_angle));
  options.max_iterations = a.max_iterations;
  options.num_threads = a.threads;
  options.colored_specular = a.colored_specular;
  for (const std::string& f : a.fix) ApplyFix(f, a.colored_specular, options.model, &options.fixed);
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
  if (!Quiet()) {
    const std::string most = "; at most " + std::to_string(options.max_iterations) + " iterations";
    options.progress = [most](const std::string& line) { Progress("fit", line + most); };
  }
  return options;
}

CaptureSpec CaptureSpecFromArgs(const FitArgs& a) {
  CaptureSpec spec;
  spec.images = a.images;
  spec.dataset = a.dataset;
  spec.dataset_mask = a.circle.empty();  // a given circle wins over the folder's mask
  for (const std::string& l : a.lights) spec.lights.push_back(ParseVector3(l, "--light"));
  spec.lights_label = "--light";
  spec.lights_file = a.lights_file;
  spec.lights_optional = a.fit_light;
  spec.intensities_file = a.intensities_file;
  spec.mask = a.mask;
  spec.read.colorspace = ParseColorspace(a.colorspace);
  spec.read.max_pixels = a.max_pixels;
  spec.saturation = a.saturation;
  return spec;
}

// The fit, or FitFailure naming the capture where the input does not allow
// one (no signal, no pixels) or the solver found nothing usable.
FitResult FitOrFail(const std::vector<Observation>& observations,
                    const FitOptions& options,
                    const std::string& label) {
  FitResult result;
  try {
    result = FitMaterial(observations, options);
  } catch (const NoSignalError& e) {
    throw FitFailure(label + ": " + e.what());
  } catch (const std::invalid_argument& e) {
    throw FitFailure(label + ": " + e.what());
  }
  if (!result.usable) {
    throw FitFailure(label + ": the fit did not converge to a usable result (" +
                     result.termination + ")");
  }
  return result;
}

// The JSON to -o or stdout, the report picture, and the summary lines.
void Publish(const FitArgs& a,
             const std::vector<Observation>& observations,
             const FitOptions& options,
             const FitResult& result,
             const ModelChoice* choice) {
  const std::string& label = observations.front().label;
  if (a.fit_light) LogResult("fit", LightsSummary(observations, result));
  std::string text;
  try {
    // Exports are judged on pictures under the fit's own lights.
    ConversionOptions conversion;
    for (const Observation& o : ObservationsWithLights(observations, result.lights))
      conversion.lights.push_back(o.light);
    text = FitResultJson(
        result, observations, options, ConvertForExports(result.material, conversion), choice);
  } catch (const std::runtime_error& e) {
    throw FitFailure(label + ": " + e.what());
  }
  WriteOutput(a.output, text);
  if (!a.report.empty()) {
    // The report shows the fit: with the lights it found.
    for (const std::string& page :
         WriteFitReportPages(a.report, ObservationsWithLights(observations, result.lights), result))
      Log("fit", "report: " + page);
  }
  LogResult("fit", FitSummary(result));
  for (const std::string& w : result.warnings) Warn("fit", w);
}

int Run(const FitArgs& a) {
  const FitOptions options = FitOptionsFromArgs(a);
  const CaptureSpec spec = CaptureSpecFromArgs(a);
  const CaptureFiles files = ResolveCapture(spec);
  for (const std::string& w : files.warnings) Warn("fit", w);
  std::vector<std::string> inputs = files.images;
  if (!files.mask.empty()) inputs.push_back(files.mask);
  CheckOutputs({a.output, a.report}, inputs);
  if (!a.report.empty())
    EncodingForPath(a.report, {});  // a bad extension fails now, not after the fit

  const Capture capture = LoadCapture(spec, files);
  // A mask gives the circle (unless --circle does) and keeps its zero area
  // out of the fit (labels, supports, dust).
  const std::vector<DetectedSphere> circles =
      ChooseSpheres({a.circle, capture.mask_path, a.sphere, capture.mask_image, a.min_confidence},
                    capture.labels,
                    capture.images,
                    "fit",
                    a.detect_each);
  const std::vector<Observation> observations =
      CaptureObservations(capture, circles, {a.circle_sigma_px, a.fit_light});
  // --model auto: each model scored, the best fitted on every image.
  FitOptions chosen = options;
  std::optional<ModelChoice> choice;
  if (a.model == "auto") {
    try {
      choice = ChooseModel(observations, options);
    } catch (const std::invalid_argument& e) {
      throw FitFailure(capture.labels.front() + ": " + e.what());
    }
    for (const std::string& row : ModelChoiceTable(*choice)) Log("fit", row);
    Log("fit", "model: " + choice->reason);
    chosen.model = choice->chosen;
    chosen.fresnel_angle = ModelFresnelAngle(chosen.model, options.fresnel_angle);
  }
  const FitResult result = FitOrFail(observations, chosen, capture.labels.front());
  Publish(a, observations, chosen, result, choice ? &*choice : nullptr);
  if (!result.converged) {
    // The JSON is written whole, marked "converged": false, for diagnosis;
    // the exit code says there is no fit.
    throw FitFailure(capture.labels.front() + ": the fit did not converge within " +
                     std::to_string(chosen.max_iterations) + " iterations (" + result.termination +
                     "); its JSON says \"converged\": false");
  }
  return kExitOk;
}

// Which pictures, lights and circle: the capture.
void AddCaptureOptions(CLI::App* sub, FitArgs* args) {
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
  AddMinConfidenceOption(sub,
                         &args->min_confidence,
                         "a detected sphere below it is refused; a --circle or --mask is used "
                         "whatever its confidence");
  sub->add_flag(
      "--detect-each",
      args->detect_each,
      "Detect the sphere in each image (the camera or sphere moved); default: one circle for all");
  sub->add_option(
         "--colorspace", args->colorspace, "auto (8-bit sRGB, 16-bit/float linear), srgb or linear")
      ->capture_default_str()
      ->check(CLI::IsMember({"auto", "srgb", "linear"}));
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
}

// What is fitted, held or known, and how sure the inputs are.
void AddModelOptions(CLI::App* sub, FitArgs* args) {
  sub->add_option("--model",
                  args->model,
                  "cook-torrance (the lecture's, default), cook-torrance-2 (two Beckmann "
                  "lobes, a sharp core m1 and a haze m2, Cook & Torrance 1982), gltf-pbr (glTF "
                  "2.0's dielectric: roughness, ior, base color; what three.js, Blender's glTF "
                  "importer and Filament render), or auto (fit each, keep the one that predicts "
                  "held-out images best, or by BIC with fewer than four images)")
      ->capture_default_str()
      ->transform(CLI::IsMember({"cook-torrance", "cook-torrance-2", "gltf-pbr", "auto"},
                                CLI::ignore_case));
  sub->add_option("--fresnel-angle", args->fresnel_angle, "incidence (c = n.l) or half (c = v.h)")
      ->capture_default_str()
      ->check(CLI::IsMember({"incidence", "half"}));
  sub->add_flag("--colored-specular",
                args->colored_specular,
                "Fit ks per color channel (metals: gold, copper); default one ks for all channels");
  sub->add_option(
      "--fix", args->fix, "Hold a parameter: NAME=VALUE (m, eta, ks, kd, ambient, kd_r, ...)");
  sub->add_flag(
      "--fit-light",
      args->fit_light,
      "Fit each image's light direction with the material, starting from the highlight and shading "
      "(given directions are then only compared)");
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
}

// How the solver runs.
void AddSolverOptions(CLI::App* sub, FitArgs* args) {
  sub->add_option("--max-iterations", args->max_iterations, "Optimiser iterations at most")
      ->capture_default_str()
      ->check(CLI::Range(0, 100000));
  sub->add_option("--threads", args->threads, "Threads (0 = all cores)")
      ->capture_default_str()
      ->check(CLI::Range(0, 256));
  sub->add_option("--loss", args->loss, "Robust loss per pixel residual: none, huber or cauchy")
      ->capture_default_str()
      ->check(CLI::IsMember({"none", "huber", "cauchy"}));
  sub->add_option("--loss-scale",
                  args->loss_scale,
                  "Residual size (linear, per unit light intensity) where the robust loss sets in")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  sub->add_flag(
      "--full-resolution",
      args->full_resolution,
      "Never average smooth pixels in blocks (done above 1M pixels to bound the fit's time)");
}

// Where the result goes.
void AddOutputOptions(CLI::App* sub, FitArgs* args) {
  sub->add_option("-o,--output", args->output, "Material JSON to write (default: stdout)");
  sub->add_option(
      "--report",
      args->report,
      "Write a picture of the fit: input, fitted, residual, used pixels, highlight profile (.png)");
}

void AddOptions(CLI::App* sub, FitArgs* args) {
  AddCaptureOptions(sub, args);
  AddModelOptions(sub, args);
  AddSolverOptions(sub, args);
  AddOutputOptions(sub, args);
}

}  // namespace

std::function<int()> SetupFitCommand(CLI::App& app) {
  return Subcommand<FitArgs>(
      app, "fit", "Fit the Cook-Torrance material of a sphere to its image(s)", AddOptions, Run);
}

}  // namespace ctfit::cli
