// `ctfit lights`: the direction of the light in each picture of a mirror
// ball, from its highlight (l = 2 (n.v) n - v), written one "x y z" line per
// image, ready for `ctfit fit --lights`.
#include "lights_command.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "cli_common.h"
#include "ctfit/capture/capture.h"
#include "ctfit/detect/highlight.h"
#include "ctfit/util/vectors_file.h"
#include "sphere_choice.h"

namespace ctfit::cli {
namespace {

struct LightsArgs {
  std::vector<std::string> images;
  std::string output;
  SphereChoice sphere;
  std::string compare;
};

int Run(const LightsArgs& a) {
  std::vector<std::string> inputs = a.images;
  if (!a.sphere.mask.empty()) inputs.push_back(a.sphere.mask);
  CheckOutputs({a.output}, inputs);
  std::vector<Eigen::Vector3d> reference;
  if (!a.compare.empty()) {
    reference = ReadVectorsFile(a.compare);
    if (reference.size() != a.images.size()) {
      throw std::runtime_error(a.compare + ": " + std::to_string(reference.size()) +
                               " directions for " + std::to_string(a.images.size()) + " images");
    }
  }
  CaptureSpec spec;
  spec.images = a.images;
  spec.lights_optional = true;  // they are what this command finds
  const std::vector<std::shared_ptr<Image>> images = LoadCapture(spec).images;
  const Circle circle = ChooseSphere(a.sphere, a.images, images, "lights").circle;
  std::ostringstream text;
  text.precision(6);
  std::vector<double> angles;
  for (size_t k = 0; k < images.size(); ++k) {
    const auto highlight = FindHighlight(*images[k], circle);
    if (!highlight)
      throw FitFailure(a.images[k] + ": no highlight on the ball (is it a mirror ball, lit?)");
    const Eigen::Vector3d l = MirrorLightDirection(circle, highlight->centroid_px);
    text << std::fixed << l.x() << " " << l.y() << " " << l.z() << "\n";
    char line[200];
    std::snprintf(line,
                  sizeof(line),
                  "%s: highlight at (%.2f, %.2f), %d px -> light %.4f %.4f %.4f",
                  a.images[k].c_str(),
                  highlight->centroid_px.x(),
                  highlight->centroid_px.y(),
                  highlight->pixels,
                  l.x(),
                  l.y(),
                  l.z());
    std::string message = line;
    if (!reference.empty()) {
      const double angle = AngleBetweenDegrees(l, reference[k]);
      angles.push_back(angle);
      std::snprintf(line, sizeof(line), " (%.2f deg from %s)", angle, a.compare.c_str());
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
  WriteOutput(a.output, text.str());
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
}

}  // namespace

std::function<int()> SetupLightsCommand(CLI::App& app) {
  return Subcommand<LightsArgs>(
      app, "lights", "Light directions from a chrome (mirror) ball's highlights", AddOptions, Run);
}

}  // namespace ctfit::cli
