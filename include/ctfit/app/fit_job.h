#pragma once
// One fit from start to end, as `ctfit fit`, each capture of `ctfit batch`
// and the Python module run it: options -> capture (files or memory) ->
// sphere -> fit -> the material JSON. Errors are the typed ones of
// ctfit/app/errors.h, with the CLI's one-line messages.

#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "ctfit/capture/capture.h"
#include "ctfit/detect/sphere_detector.h"
#include "ctfit/fit/fit_material.h"

namespace ctfit {

// What `ctfit fit` takes after parsing; the defaults are its defaults.
struct FitJobOptions {
  // The capture: images with lights (or a lights file), or a dataset folder.
  std::vector<std::string> images;
  std::vector<std::string> lights;  // "X,Y,Z" toward the light: one for all images or one per image
  std::string lights_file;
  std::string intensities_file;
  std::string dataset;
  std::string circle;  // "CX,CY,R" in pixels, or empty: from the mask or detected
  std::string mask;
  // "K=ALBEDO": a second sphere of known diffuse albedo in the same pictures
  // (app/reference.h) that makes the material absolute; empty: none.
  std::string reference;
  int sphere = 0;  // 1-based choice among detected spheres; 0 = the best
  double min_confidence = kDefaultMinConfidence;  // a detected sphere's, to be used
  bool detect_each = false;
  std::string colorspace = "auto";
  double saturation = 0.0;  // 0: the format's maximum only
  int64_t max_pixels = ReadOptions{}.max_pixels;
  // The model and what is held.
  std::string model = "cook-torrance";  // or "gltf-pbr", "auto"
  std::string fresnel_angle = "incidence";
  std::vector<std::string> fix;  // "NAME=VALUE", as --fix takes them
  bool colored_specular = false;
  bool fit_light = false;
  double eta_prior = 1.5;
  bool free_eta = false;
  double light_sigma_deg = FitOptions{}.light_sigma_deg;
  double circle_sigma_px = -1.0;  // < 0: the detection's or mask's own
  std::string pixel_footprint = "area";
  // The solver.
  int max_iterations = 200;
  int threads = 0;  // 0: all cores
  std::string loss = "none";
  double loss_scale = 0.02;
  bool full_resolution = false;
  // Outputs: `output` is only checked (writable, not an input) before the
  // work, the caller writes the JSON; `report` (a PNG) is written here.
  std::string output;
  std::string report;
};

// Where a job says what it does as it goes; any may be empty.
struct FitJobLog {
  std::function<void(const std::string&)> info;      // "sphere detected in ...", the model table
  std::function<void(const std::string&)> progress;  // the solver's iterations
  std::function<void(const std::string&)> result;    // the fit's summary line
  std::function<void(const std::string&)> warning;   // as each arises (also in the result)
};

struct FitJobResult {
  std::string text;  // the material JSON document, as `ctfit fit` writes it
  nlohmann::json json;
  std::vector<std::string> warnings;
  std::vector<std::string> inputs;  // the files read (images, mask, lights, intensities)
};

// The fit's options from the job's; throws UsageError for a bad value.
FitOptions FitOptionsFromJob(const FitJobOptions& job);
// The capture's files from the job's, before anything is read.
CaptureSpec CaptureSpecFromJob(const FitJobOptions& job);

// The files a job reads (images, mask, lights and intensities files, a
// dataset's lists), resolved without decoding any image: what a resumed
// batch compares its outputs' times with. Throws as RunFitJob.
std::vector<std::string> FitJobInputs(const FitJobOptions& job);

// Resolves and reads the capture, checks the outputs against the inputs, and
// fits (FitCapture). Throws UsageError, FileError or FitFailure.
FitJobResult RunFitJob(const FitJobOptions& job, const FitJobLog& log = {});

// Fits a capture already in memory (the job's capture fields are ignored,
// its circle, mask choice and model options are used). Throws UsageError,
// FileError or FitFailure; a fit that ran but did not converge throws
// FitFailure with its JSON in `document`.
FitJobResult FitCapture(const FitJobOptions& job,
                        const Capture& capture,
                        const FitJobLog& log = {});

// Runs `body`, turning std::invalid_argument into UsageError and any other
// std::runtime_error into FileError (FitFailure and the typed errors pass as
// they are), so that callers see only the three kinds.
void TranslateErrors(const std::function<void()>& body);

}  // namespace ctfit
