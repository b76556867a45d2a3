// `ctfit fit`: fits the material of a sphere to one or more images of it.
#include "fit_command.h"

#include <cstdio>
#include <iostream>
#include <memory>

#include "cli_common.h"
#include "ctfit/fit/fit_material.h"
#include "ctfit/image/image_io.h"
#include "ctfit/material/conventions.h"
#include "ctfit/material/material_json.h"
#include "ctfit/util/atomic_file.h"
#include "ctfit/util/parse.h"

namespace ctfit::cli {
namespace {

struct FitArgs {
  std::vector<std::string> images;
  std::vector<std::string> lights;
  std::string circle;
  std::string output;
  std::string colorspace = "auto";
  std::string fresnel_angle = "incidence";
  std::vector<std::string> fix;
  int max_iterations = 200;
  int threads = 0;
  bool quiet = false;
};

// "--fix eta=1.5", "--fix kd=0.5,0.3,0.2", "--fix kd_r=0.5".
void ApplyFix(const std::string& text, FixedParameters* fixed) {
  const size_t eq = text.find('=');
  if (eq == std::string::npos) {
    throw UsageError("--fix " + text + ": expected NAME=VALUE (e.g. eta=1.5)");
  }
  const std::string name = text.substr(0, eq);
  const std::string value = text.substr(eq + 1);
  if (name == "kd" || name == "ambient") {
    const Eigen::Vector3d rgb = ParseRgb(value, "--fix " + name);
    const int first = name == "kd" ? kParamKdR : kParamAmbientR;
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

std::string Summary(const FitResult& r) {
  char line[512];
  const Material& m = r.material;
  std::snprintf(line, sizeof(line),
                "m=%.4g eta=%.4g ks=%.4g kd=(%.4g,%.4g,%.4g) ambient=(%.3g,%.3g,%.3g) "
                "rmse=%.3g pixels=%zu iterations=%d (%s) %.2f s",
                m.m, m.eta, m.ks, m.kd.x(), m.kd.y(), m.kd.z(), m.ambient.x(), m.ambient.y(),
                m.ambient.z(), r.rmse, r.pixels, r.iterations, r.termination.c_str(), r.seconds);
  return line;
}

int Run(const FitArgs& a) {
  // Options first: a usage error must not wait for image decoding.
  FitOptions options;
  options.fresnel_angle = ParseFresnelAngle(a.fresnel_angle);
  options.max_iterations = a.max_iterations;
  options.num_threads = a.threads;
  for (const std::string& f : a.fix) ApplyFix(f, &options.fixed);
  options.Check();
  if (!a.quiet) options.progress = [](const std::string& line) { Log("fit", line); };

  if (a.circle.empty()) {
    throw UsageError("--circle CX,CY,R is required (sphere detection comes with `ctfit detect`)");
  }
  const auto c = ParseNumbers(a.circle, 3, "--circle");
  const Circle circle{c[0], c[1], c[2]};
  try {
    circle.Check();
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--circle: ") + e.what());
  }
  if (a.lights.size() != 1 && a.lights.size() != a.images.size()) {
    throw UsageError("--light: give one direction for all images or one per image (" +
                     std::to_string(a.images.size()) + " images, " +
                     std::to_string(a.lights.size()) + " lights)");
  }
  std::vector<Eigen::Vector3d> lights;
  for (const std::string& l : a.lights) {
    const Eigen::Vector3d d = ParseVector3(l, "--light");
    NormalizedDirection(d, "--light");
    if (d.z() <= 0 && d.head<2>().norm() < 1e-12) {
      throw UsageError("--light " + l + ": points away from the camera; nothing it lights is visible");
    }
    lights.push_back(d);
  }
  if (!a.output.empty()) CheckOutputIsNotAnInput(a.output, a.images);

  ReadOptions read;
  read.colorspace = ParseColorspace(a.colorspace);
  std::vector<Observation> observations;
  for (size_t k = 0; k < a.images.size(); ++k) {
    Observation o;
    o.image = std::make_shared<Image>(ReadImage(a.images[k], read));
    o.sphere = circle;
    o.light = lights.size() == 1 ? lights[0] : lights[k];
    o.label = a.images[k];
    observations.push_back(std::move(o));
  }

  FitResult result;
  try {
    result = FitMaterial(observations, options);
  } catch (const std::invalid_argument& e) {
    // No pixels etc.: the input does not allow a fit.
    throw FitFailure(a.images.front() + ": " + e.what());
  }
  if (!result.usable) {
    throw FitFailure(a.images.front() + ": the fit did not converge to a usable result (" +
                     result.termination + ")");
  }
  std::string text;
  try {
    text = FitResultJson(result, observations, options);
  } catch (const std::runtime_error& e) {
    throw FitFailure(a.images.front() + ": " + e.what());
  }
  if (a.output.empty()) {
    std::cout << text;
  } else {
    WriteTextFileAtomically(a.output, text);
  }
  Log("fit", Summary(result));
  for (const std::string& w : result.warnings) Log("fit", "warning: " + w);
  return kExitOk;
}

}  // namespace

std::function<int()> SetupFitCommand(CLI::App& app) {
  auto args = std::make_shared<FitArgs>();
  CLI::App* sub = app.add_subcommand("fit", "Fit the Cook-Torrance material of a sphere to its image(s)");
  sub->add_option("images", args->images, "Image(s) of the sphere")->required()->check(CLI::ExistingPath);
  sub->add_option("--light", args->lights,
                  "Direction toward the light X,Y,Z, camera frame (once, or once per image)")
      ->required();
  sub->add_option("--circle", args->circle, "Sphere in the image CX,CY,R in pixels");
  sub->add_option("-o,--output", args->output, "Material JSON to write (default: stdout)");
  sub->add_option("--colorspace", args->colorspace,
                  "auto (8-bit sRGB, 16-bit/float linear), srgb or linear")->capture_default_str()
      ->check(CLI::IsMember({"auto", "srgb", "linear"}));
  sub->add_option("--fresnel-angle", args->fresnel_angle, "incidence (c = n.l) or half (c = v.h)")->capture_default_str()
      ->check(CLI::IsMember({"incidence", "half"}));
  sub->add_option("--fix", args->fix, "Hold a parameter: NAME=VALUE (m, eta, ks, kd, ambient, kd_r, ...)");
  sub->add_option("--max-iterations", args->max_iterations, "Optimiser iterations at most")->capture_default_str()
      ->check(CLI::Range(0, 100000));
  sub->add_option("--threads", args->threads, "Threads (0 = all cores)")->capture_default_str()->check(CLI::Range(0, 256));
  sub->add_flag("-q,--quiet", args->quiet, "No progress lines");
  return [args] { return RunGuarded("fit", [args] { return Run(*args); }); };
}

}  // namespace ctfit::cli
