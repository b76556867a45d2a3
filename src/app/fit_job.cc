// One fit from start to end: the options checked first (a usage error must
// not wait for image decoding), the capture resolved and read, the sphere
// chosen, the material fitted, and its JSON made.
#include "ctfit/app/fit_job.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>

#include "ctfit/app/errors.h"
#include "ctfit/app/fix_parameters.h"
#include "ctfit/app/reference.h"
#include "ctfit/app/sphere_choice.h"
#include "ctfit/capture/capture_observations.h"
#include "ctfit/export/export_conversions.h"
#include "ctfit/fit/fit_result_json.h"
#include "ctfit/fit/fit_summary.h"
#include "ctfit/fit/model_choice.h"
#include "ctfit/image/image_io.h"
#include "ctfit/material/conventions.h"
#include "ctfit/material/material_json_blocks.h"
#include "ctfit/report/fit_report.h"
#include "ctfit/util/atomic_file.h"
#include "ctfit/util/median.h"
#include "ctfit/util/parse.h"

namespace ctfit {
namespace {

void Say(const std::function<void(const std::string&)>& sink, const std::string& line) {
  if (sink) sink(line);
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

// --model auto: each model scored, the best one's options.
FitOptions ChosenModel(const std::vector<Observation>& observations,
                       const FitOptions& options,
                       const FitJobLog& log,
                       std::optional<ModelChoice>* choice) {
  try {
    *choice = ChooseModel(observations, options);
  } catch (const std::invalid_argument& e) {
    throw FitFailure(observations.front().label + ": " + e.what());
  }
  for (const std::string& row : ModelChoiceTable(**choice)) Say(log.info, row);
  Say(log.info, "model: " + (*choice)->reason);
  FitOptions chosen = options;
  chosen.model = (*choice)->chosen;
  chosen.fresnel_angle = ModelFresnelAngle(chosen.model, options.fresnel_angle);
  return chosen;
}

// The JSON, the report picture, and the summary lines.
FitJobResult Publish(const FitJobOptions& job,
                     const std::vector<Observation>& observations,
                     const FitOptions& options,
                     const FitResult& result,
                     const ModelChoice* choice,
                     const ReferenceMeasurement* reference,
                     const MaterialVector& reference_part,
                     const FitJobLog& log) {
  const std::string& label = observations.front().label;
  if (job.fit_light) Say(log.result, LightsSummary(observations, result));
  FitJobResult out;
  try {
    // Exports are judged on pictures under the fit's own lights.
    ConversionOptions conversion;
    for (const Observation& o : ObservationsWithLights(observations, result.lights))
      conversion.lights.push_back(o.light);
    nlohmann::ordered_json document = FitResultDocument(
        result, observations, options, ConvertForExports(result.material, conversion), choice);
    if (reference) AddReferenceToDocument(*reference, reference_part, result.material, &document);
    out.text = DumpFiniteJson(document);
  } catch (const std::runtime_error& e) {
    throw FitFailure(label + ": " + e.what());
  }
  out.json = nlohmann::json::parse(out.text);
  if (!job.report.empty()) {
    // The report shows the fit: with the lights it found.
    for (const std::string& page : WriteFitReportPages(
             job.report, ObservationsWithLights(observations, result.lights), result))
      Say(log.info, "report: " + page);
  }
  Say(log.result, FitSummary(result));
  for (const std::string& w : result.warnings) Say(log.warning, w);
  out.warnings = result.warnings;
  return out;
}

}  // namespace

FitOptions FitOptionsFromJob(const FitJobOptions& job) {
  FitOptions options;
  options.model = job.model == "auto" ? ModelKind::kCookTorrance : ParseModelKind(job.model);
  options.fresnel_angle = ModelFresnelAngle(options.model, ParseFresnelAngle(job.fresnel_angle));
  options.max_iterations = job.max_iterations;
  options.num_threads = job.threads;
  options.colored_specular = job.colored_specular;
  for (const std::string& f : job.fix)
    ApplyFix(f, job.colored_specular, options.model, &options.fixed);
  options.fit_light = job.fit_light;
  if (job.full_resolution) options.selection.max_full_resolution_pixels = 0;
  options.selection.footprint = ParsePixelFootprint(job.pixel_footprint);
  options.loss.kind = ParseLossKind(job.loss);
  options.loss.scale = job.loss_scale;
  options.eta_prior = job.eta_prior;
  options.free_eta = job.free_eta;
  options.light_sigma_deg = job.light_sigma_deg;
  if (job.free_eta && options.fixed[kParamEta])
    throw UsageError("--free-eta and --fix eta: give one of them");
  if (!job.reference.empty()) CheckReferenceIsNotTheSphere(job);
  options.Check();
  return options;
}

CaptureSpec CaptureSpecFromJob(const FitJobOptions& job) {
  CaptureSpec spec;
  spec.images = job.images;
  spec.dataset = job.dataset;
  spec.dataset_mask = job.circle.empty();  // a given circle wins over the folder's mask
  for (const std::string& l : job.lights) spec.lights.push_back(ParseVector3(l, "--light"));
  spec.lights_label = "--light";
  spec.lights_file = job.lights_file;
  spec.lights_optional = job.fit_light;
  spec.intensities_file = job.intensities_file;
  spec.mask = job.mask;
  spec.read.colorspace = ParseColorspace(job.colorspace);
  spec.read.max_pixels = job.max_pixels;
  spec.saturation = job.saturation;
  return spec;
}

FitJobResult FitCapture(const FitJobOptions& job, const Capture& capture, const FitJobLog& log) {
  FitJobResult out;
  TranslateErrors([&] {
    FitOptions options = FitOptionsFromJob(job);
    if (log.progress) {
      const std::string most =
          "; at most " + std::to_string(options.max_iterations) + " iterations";
      options.progress = [most, &log](const std::string& line) { log.progress(line + most); };
    }
    // The reference first: it sets the light the measured sphere is seen in.
    std::optional<ReferenceMeasurement> reference;
    if (!job.reference.empty()) {
      reference = MeasureReference(ParseReference(job.reference), job, capture, log);
      Say(log.info, ReferenceSummary(*reference));
    }
    const ReferenceMeasurement* ref = reference ? &*reference : nullptr;
    // A mask gives the circle (unless a circle is given) and keeps its zero
    // area out of the fit (labels, supports, dust).
    const std::vector<DetectedSphere> circles =
        ref ? ChooseMeasuredSpheres(job, capture, *ref, log.info)
            : ChooseSpheres({job.circle,
                             capture.mask_path,
                             job.sphere,
                             capture.mask_image,
                             job.min_confidence,
                             {}},
                            capture.labels,
                            capture.images,
                            log.info,
                            job.detect_each);
    const std::vector<Observation> observations =
        CaptureObservations(ref ? WithReferenceLight(capture, *ref) : capture,
                            circles,
                            {job.circle_sigma_px, job.fit_light});
    std::optional<ModelChoice> choice;
    const FitOptions chosen =
        job.model == "auto" ? ChosenModel(observations, options, log, &choice) : options;
    FitResult result = FitOrFail(observations, chosen, capture.labels.front());
    MaterialVector reference_part{};
    if (ref) {
      reference_part = AddReferenceUncertainty(*ref, &result);
      for (const std::string& w : ReferenceWarnings(*ref, result)) result.warnings.push_back(w);
    }
    out = Publish(
        job, observations, chosen, result, choice ? &*choice : nullptr, ref, reference_part, log);
    if (!result.converged) {
      // The JSON is made whole, marked "converged": false, for diagnosis;
      // the error says there is no fit.
      throw FitFailure(capture.labels.front() + ": the fit did not converge within " +
                           std::to_string(chosen.max_iterations) + " iterations (" +
                           result.termination + "); its JSON says \"converged\": false",
                       out.text);
    }
  });
  return out;
}

std::vector<std::string> FitJobInputs(const FitJobOptions& job) {
  std::vector<std::string> inputs;
  TranslateErrors([&] {
    const CaptureSpec spec = CaptureSpecFromJob(job);
    const CaptureFiles files = ResolveCapture(spec);
    inputs = files.images;
    for (const std::string& f : {files.mask, spec.lights_file, spec.intensities_file})
      if (!f.empty()) inputs.push_back(f);
    if (!spec.dataset.empty()) {
      // The folder's lists say which images and lights there are.
      for (const char* list : {"filenames.txt", "light_directions.txt", "light_intensities.txt"}) {
        const std::string path = spec.dataset + "/" + list;
        if (std::filesystem::exists(path)) inputs.push_back(path);
      }
    }
  });
  return inputs;
}

FitJobResult RunFitJob(const FitJobOptions& job, const FitJobLog& log) {
  Capture capture;
  std::vector<std::string> inputs;
  TranslateErrors([&] {
    FitOptionsFromJob(job);  // a usage error must not wait for image decoding
    const CaptureSpec spec = CaptureSpecFromJob(job);
    const CaptureFiles files = ResolveCapture(spec);
    for (const std::string& w : files.warnings) Say(log.warning, w);
    inputs = files.images;
    if (!files.mask.empty()) inputs.push_back(files.mask);
    for (const std::string& out : {job.output, job.report})
      if (!out.empty()) CheckOutputPath(out);
    for (const std::string& out : {job.output, job.report})
      if (!out.empty()) CheckOutputIsNotAnInput(out, inputs);
    if (!job.report.empty())
      EncodingForPath(job.report, {});  // a bad extension fails now, not after the fit
    capture = LoadCapture(spec, files);
  });
  FitJobResult out = FitCapture(job, capture, log);
  out.inputs = inputs;
  return out;
}

void TranslateErrors(const std::function<void()>& body) {
  try {
    body();
  } catch (const UsageError&) {
    throw;
  } catch (const FileError&) {
    throw;
  } catch (const FitFailure&) {
    throw;
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  } catch (const std::bad_alloc&) {
    throw;
  } catch (const std::runtime_error& e) {
    throw FileError(e.what());
  }
}

}  // namespace ctfit
