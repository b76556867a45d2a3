// `ctfit fit`: fits the material of a sphere to one or more images of it.
// Parsing and printing only; the fit itself is the library's RunFitJob.
#include "fit_command.h"

#include "cli_common.h"
#include "ctfit/app/fit_job.h"

namespace ctfit::cli {
namespace {

using FitArgs = FitJobOptions;

int Run(const FitArgs& a) {
  FitJobLog log;
  log.info = LogFor("fit");
  if (!Quiet()) log.progress = [](const std::string& line) { Progress("fit", line); };
  log.result = [](const std::string& line) { LogResult("fit", line); };
  log.warning = [](const std::string& line) { Warn("fit", line); };
  try {
    WriteOutput(a.output, RunFitJob(a, log).text);
  } catch (const FitFailure& e) {
    // A fit that did not converge is written whole, marked so, for
    // diagnosis; the exit code says there is no fit.
    if (!e.document.empty()) WriteOutput(a.output, e.document);
    throw;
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
  sub->add_option("--reference",
                  args->reference,
                  "K=ALBEDO: a second sphere in the same pictures with known diffuse albedo (a "
                  "grey or white ball; K its number in ctfit detect, or its circle CX,CY,R; "
                  "ALBEDO one value or R,G,B, e.g. 2=0.18): it measures the light, so kd, ks "
                  "and ambient come out absolute (albedo = pi kd)");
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
      "Write pictures of the fit (.png; eight images a page: FILE.png, FILE.2.png, ...): the "
      "verdicts and warnings, and per image input, fitted, residual, the pixels the fit used, "
      "the highlight profile and a polar plot of the light (fitted against given with "
      "--fit-light)");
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
