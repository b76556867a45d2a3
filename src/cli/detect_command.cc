// `ctfit detect`: finds the spheres in an image and prints them as JSON.
#include "detect_command.h"

#include <cstdio>
#include <nlohmann/json.hpp>

#include "cli_common.h"
#include "ctfit/detect/overlay.h"
#include "ctfit/detect/sphere_detector.h"
#include "ctfit/image/image_io.h"

namespace ctfit::cli {
namespace {

struct DetectArgs {
  std::string image;
  std::string overlay;
  std::string output;
  std::string mask;
  double min_radius = 0;
  double max_radius = 0;
  double min_confidence = kDefaultMinConfidence;
  int64_t max_pixels = ReadOptions{}.max_pixels;
};

int Run(const DetectArgs& a) {
  DetectOptions options;
  options.min_radius_px = a.min_radius;
  options.max_radius_px = a.max_radius;
  options.min_confidence = a.min_confidence;
  options.Check();
  std::vector<std::string> inputs = {a.image};
  if (!a.mask.empty()) inputs.push_back(a.mask);
  CheckOutputs({a.overlay, a.output}, inputs);
  ReadOptions read;
  read.max_pixels = a.max_pixels;
  const Image image = ReadImage(a.image, read);
  std::vector<DetectedSphere> spheres;
  if (!a.mask.empty()) {
    spheres.push_back(SphereFromMask(ReadMaskImage(a.mask)));
    // Reported, not enforced: the user drew the mask.
    spheres[0].confidence = SphereShadingEvidence(image, spheres[0].circle).confidence;
  } else {
    spheres = DetectSpheres(image, options);
  }
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const DetectedSphere& s : spheres) {
    list.push_back({{"cx", s.circle.cx_px},
                    {"cy", s.circle.cy_px},
                    {"radius", s.circle.radius_px},
                    {"confidence", s.confidence},
                    {"score", s.score},
                    {"edge_points", s.edge_points},
                    {"residual_px", s.residual_px}});
  }
  if (!a.overlay.empty()) WriteDetectionOverlay(a.overlay, image, spheres);
  if (spheres.empty()) {
    throw FitFailure(a.image +
                     ": no sphere found; give the circle with --circle CX,CY,R or a --mask");
  }
  WriteOutput(a.output, list.dump(2) + "\n");
  char line[240];
  std::snprintf(line,
                sizeof(line),
                "%zu sphere%s; best (%.2f, %.2f) r %.2f px, confidence %.2f, %d edge points, "
                "residual %.3f px",
                spheres.size(),
                spheres.size() == 1 ? "" : "s",
                spheres[0].circle.cx_px,
                spheres[0].circle.cy_px,
                spheres[0].circle.radius_px,
                spheres[0].confidence,
                spheres[0].edge_points,
                spheres[0].residual_px);
  Log("detect", line);
  return kExitOk;
}

void AddOptions(CLI::App* sub, DetectArgs* args) {
  sub->add_option("image", args->image, "Image to search")->required();
  sub->add_option("--overlay", args->overlay, "Write a picture with the circles drawn (.png/.jpg)");
  sub->add_option("-o,--output", args->output, "Write the JSON list here (default: stdout)");
  sub->add_option("--max-pixels",
                  args->max_pixels,
                  "Refuse images with more pixels than this, before allocating them")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  sub->add_option("--mask", args->mask, "Take the circle from this mask's boundary instead");
  sub->add_option(
         "--min-radius", args->min_radius, "Smallest radius sought, px (0: 2% of the shorter side)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option(
         "--max-radius", args->max_radius, "Largest radius sought, px (0: 60% of the shorter side)")
      ->check(CLI::NonNegativeNumber);
  AddMinConfidenceOption(sub, &args->min_confidence, "circles below it are not reported");
}

}  // namespace

std::function<int()> SetupDetectCommand(CLI::App& app) {
  return Subcommand<DetectArgs>(
      app,
      "detect",
      "Find the spheres in an image (sub-pixel circles, most confident first)",
      AddOptions,
      Run);
}

}  // namespace ctfit::cli
