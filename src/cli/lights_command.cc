// `ctfit lights`: the direction of the light in each picture of a mirror
// ball, from its highlight (l = 2 (n.v) n - v), written one "x y z" line per
// image, ready for `ctfit fit --lights`.
#include "lights_command.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "cli_common.h"
#include "ctfit/app/sphere_choice.h"
#include "ctfit/capture/capture.h"
#include "ctfit/detect/highlight.h"
#include "ctfit/image/image.h"
#include "ctfit/util/parse.h"
#include "ctfit/util/vectors_file.h"

namespace ctfit::cli {
namespace {

struct LightsArgs {
  std::vector<std::string> images;
  std::string output;
  SphereChoice sphere;
  std::string compare;
  std::string colorspace = "auto";
};

// A file named as a mask ("chrome.mask.tga", "mask.png") is not a picture
// of the ball under a light; a glob such as chrome/chrome.*.tga catches one.
bool NamedAsMask(const std::string& path) {
  return ToLower(std::filesystem::path(path).filename().string()).find("mask") != std::string::npos;
}

// The pictures among `images`, a note for each file skipped as a mask.
std::vector<std::string> PicturesOnly(const std::vector<std::string>& images) {
  std::vector<std::string> pictures;
  for (const std::string& path : images) {
    if (!NamedAsMask(path)) {
      pictures.push_back(path);
    } else {
      Log("lights", "skipping " + path + ": a mask by its name (give it with --mask to use it)");
    }
  }
  if (pictures.empty()) throw UsageError("images: every file given is named as a mask");
  return pictures;
}

// One line for an image's light: the numbers, then its filename, so that fit
// can tell when images are given in another order.
std::string LightLine(const Eigen::Vector3d& l, const std::string& image) {
  char line[120];
  std::snprintf(line, sizeof(line), "%.6f %.6f %.6f", l.x(), l.y(), l.z());
  return std::string(line) + "  # " + std::filesystem::path(image).filename().string() + "\n";
}

std::string HighlightMessage(const std::string& image,
                             const Highlight& highlight,
                             const Eigen::Vector3d& l) {
  char line[200];
  std::snprintf(line,
                sizeof(line),
                "%s: highlight at (%.2f, %.2f), %d px -> light %.4f %.4f %.4f",
                image.c_str(),
                highlight.centroid_px.x(),
                highlight.centroid_px.y(),
                highlight.pixels,
                l.x(),
                l.y(),
                l.z());
  return line;
}

int Run(const LightsArgs& a) {
  const std::vector<std::string> pictures = PicturesOnly(a.images);
  std::vector<std::string> inputs = a.images;
  if (!a.sphere.mask.empty()) inputs.push_back(a.sphere.mask);
  CheckOutputs({a.output}, inputs);
  std::vector<Eigen::Vector3d> reference;
  if (!a.compare.empty()) {
    reference = ReadVectorsFile(a.compare);
    if (reference.size() != pictures.size()) {
      throw std::runtime_error(a.compare + ": " + std::to_string(reference.size()) +
                               " directions for " + std::to_string(pictures.size()) + " images");
    }
  }
  CaptureSpec spec;
  spec.images = pictures;
  spec.lights_optional = true;  // they are what this command finds
  spec.read.colorspace = ParseColorspace(a.colorspace);
  const std::vector<std::shared_ptr<Image>> images = LoadCapture(spec).images;
  const Circle circle = ChooseSphere(a.sphere, pictures, images, LogFor("lights")).circle;
  std::string text;
  std::vector<double> angles;
  for (size_t k = 0; k < images.size(); ++k) {
    const auto highlight = FindHighlight(*images[k], circle);
    if (!highlight)
      throw FitFailure(pictures[k] + ": no highlight on the ball (is it a mirror ball, lit?)");
    const Eigen::Vector3d l = MirrorLightDirection(circle, highlight->centroid_px);
    text += LightLine(l, pictures[k]);
    std::string message = HighlightMessage(pictures[k], *highlight, l);
    if (!reference.empty()) {
      angles.push_back(AngleBetweenDegrees(l, reference[k]));
      char line[160];
      std::snprintf(line, sizeof(line), " (%.2f deg from %s)", angles.back(), a.compare.c_str());
      message += line;
    }
    Log("lights", message);
  }
  if (!angles.empty()) {
    char line[160];
    std::snprintf(line,
                  sizeof(line),
                  "angle to %s: median %.2f deg, max %.2f deg",
                  a.compare.c_str(),
                  Median(angles),
                  *std::max_element(angles.begin(), angles.end()));
    Log("lights", line);
  }
  WriteOutput(a.output, text);
  return kExitOk;
}

void AddOptions(CLI::App* sub, LightsArgs* args) {
  sub->add_option("images", args->images, "Pictures of the mirror ball, one per light")->required();
  sub->add_option(
      "-o,--output", args->output, "Write the directions here, one 'x y z' line per image");
  sub->add_option("--circle", args->sphere.circle, "The ball's circle CX,CY,R (default: detected)");
  sub->add_option("--mask", args->sphere.mask, "Take the ball's circle from this mask");
  sub->add_option("--sphere", args->sphere.sphere, "Use the K-th detected sphere")
      ->check(CLI::PositiveNumber);
  sub->add_option(
      "--compare", args->compare, "Report the angle to these directions (a lights file)");
  sub->add_option(
         "--colorspace", args->colorspace, "auto (8-bit sRGB, 16-bit/float linear), srgb or linear")
      ->capture_default_str()
      ->check(CLI::IsMember({"auto", "srgb", "linear"}));
}

}  // namespace

std::function<int()> SetupLightsCommand(CLI::App& app) {
  return Subcommand<LightsArgs>(
      app, "lights", "Light directions from a chrome (mirror) ball's highlights", AddOptions, Run);
}

}  // namespace ctfit::cli
