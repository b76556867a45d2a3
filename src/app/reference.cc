// The reference sphere: parsed, found, fitted with the lecture's model, and
// turned into the light's intensity that makes the measured material absolute.
#include "ctfit/app/reference.h"

#include <cmath>
#include <cstdio>

#include "ctfit/app/errors.h"
#include "ctfit/app/sphere_choice.h"
#include "ctfit/capture/capture_observations.h"
#include "ctfit/detect/sphere_evidence.h"
#include "ctfit/material/material_json_blocks.h"
#include "ctfit/util/parse.h"

namespace ctfit {
namespace {

using json = nlohmann::ordered_json;

// A reference whose fit leaves residuals this many times the measured
// sphere's (in the pictures' units, so the camera's noise is the same) is
// not explained as the matte ball assumed, and the fit says so.
constexpr double kReferenceMisfitRatio = 2.0;

const char* const kChannelNames[3] = {"red", "green", "blue"};

Eigen::Vector3d Sigmas(const Eigen::Matrix3d& covariance) {
  return covariance.diagonal().cwiseMax(0.0).cwiseSqrt();
}

// The fit's covariance of the material's slots, from its sigmas and
// correlations.
Eigen::Matrix<double, kNumMaterialParameters, kNumMaterialParameters> Covariance(
    const FitResult& r) {
  const Eigen::Map<const Eigen::Matrix<double, kNumMaterialParameters, 1>> s(r.sigma.data());
  return s.asDiagonal() * r.correlation * s.asDiagonal();
}

// The reference's circle in each image (one for all, or with --detect-each
// each image's own), and where it came from. A sphere not found is the
// reference's failure, with the reference's remedy.
std::vector<DetectedSphere> FindReference(const ReferenceSpec& spec,
                                          const FitJobOptions& job,
                                          const Capture& capture,
                                          const FitJobLog& log,
                                          std::string* source) {
  if (spec.circle) {
    DetectedSphere given;
    given.circle = *spec.circle;
    given.confidence = SphereShadingEvidence(*capture.images.front(), given.circle).confidence;
    *source = "--reference circle";
    return std::vector<DetectedSphere>(capture.images.size(), given);
  }
  SphereChoice choice;
  choice.sphere = spec.sphere;
  choice.min_confidence = job.min_confidence;
  const ChoiceLog say = [&log](const std::string& line) {
    if (log.info) log.info("reference: " + line);
  };
  *source = "detected sphere " + std::to_string(spec.sphere);
  const std::string named = "--reference " + std::to_string(spec.sphere);
  try {
    return ChooseSpheres(choice, capture.labels, capture.images, say, job.detect_each);
  } catch (const UsageError& e) {
    const std::string what = e.what();  // --sphere's words
    const size_t at = what.find("--sphere ");
    if (at == std::string::npos) throw;
    throw UsageError(what.substr(0, at) + "--reference " + what.substr(at + 9));
  } catch (const FitFailure& e) {
    std::string what = e.what();
    const size_t hint = what.find("; give the circle with");
    if (hint != std::string::npos) what.resize(hint);
    throw FitFailure(named + ": " + what +
                     "; give the reference's circle as --reference CX,CY,R=ALBEDO");
  }
}

// Whether the reference's first fit found no highlight: ks below 3 sigma
// or, where the covariance failed (m and eta are then not determined), ks at
// its bound or the specular under 1% of the light. A matte ball is better
// measured by Lambert's model, whose kd does not trade with an empty lobe; a
// glossy ball is not, its highlight would pull kd up.
bool Matte(const FitResult& r) {
  constexpr double kMatteSpecularFraction = 0.01;
  if (r.covariance_ok) return !(r.material.ks[0] > 3.0 * r.sigma[kParamKs]);
  return r.status[kParamKs] == ParameterStatus::kBound ||
         r.specular_fraction < kMatteSpecularFraction;
}

// The fit options of the reference: the job's solver and light handling,
// the lecture's model with nothing held (--fix speaks of the measured
// sphere), or for a matte ball, whose highlight determines nothing, Lambert's
// (ks held at 0, so m and eta play no part).
FitOptions ReferenceFitOptions(const FitJobOptions& job, bool lambert) {
  FitJobOptions reference = job;
  reference.reference.clear();
  reference.model = "cook-torrance";
  reference.fresnel_angle = "incidence";
  reference.fix.clear();
  if (lambert) reference.fix = {"ks=0", "m=0.3", "eta=1.5"};
  reference.colored_specular = false;
  reference.free_eta = false;
  reference.circle_sigma_px = -1.0;
  return FitOptionsFromJob(reference);
}

// The channel weights a slot's value scales with: its own channel, or the
// mean of the three for a weight shared by all channels.
std::optional<Eigen::Vector3d> ChannelWeights(int slot, bool colored_specular, ModelKind model) {
  const auto unit = [](int c) { return Eigen::Vector3d(Eigen::Vector3d::Unit(c)); };
  if (slot >= kParamKdR && slot <= kParamKdB) return unit(slot - kParamKdR);
  if (slot >= kParamAmbientR && slot <= kParamAmbientB) return unit(slot - kParamAmbientR);
  const bool specular = slot == kParamKs || slot == kParamKsG || slot == kParamKsB ||
                        (slot == kParamKs2 && ModelUsesSlot(model, kParamKs2));
  if (!specular) return std::nullopt;
  if (!colored_specular || slot == kParamKs2) return Eigen::Vector3d::Constant(1.0 / 3.0);
  return unit(slot == kParamKs ? 0 : slot - kParamKsG + 1);
}

json ReferenceJson(const ReferenceMeasurement& reference) {
  const Eigen::Vector3d kd_sigma = Sigmas(reference.kd_covariance);
  const Eigen::Vector3d light_relative_sigma = Sigmas(reference.log_light_covariance);
  json sphere = {{"cx", reference.circle.cx_px},
                 {"cy", reference.circle.cy_px},
                 {"radius", reference.circle.radius_px}};
  const bool lambert = reference.model == "lambert";
  return {{"source", reference.source},
          {"sphere", sphere},
          {"confidence", reference.confidence},
          {"albedo", JsonVector(reference.spec.albedo)},
          {"kd", JsonVector(reference.kd)},
          {"kd_sigma", JsonVector(kd_sigma)},
          {"model", reference.model},
          {"model_reason",
           lambert ? "no highlight (ks below 3 sigma, or at 0 without a covariance): ks held "
                     "at 0, so its kd does not trade with an empty lobe"
                   : "fitted with nothing held"},
          {"m", lambert ? json(nullptr) : json(reference.m)},
          {"ks", reference.ks},
          {"rmse", reference.rmse},
          {"light_intensity", JsonVector(reference.light)},
          {"light_intensity_relative_sigma", JsonVector(light_relative_sigma)},
          {"rule",
           "the reference sphere is fitted with cook-torrance on the same images, lights and "
           "given intensities (ks held at 0 where its highlight determines nothing); "
           "light_intensity = pi kd / albedo per channel (a Lambertian surface of albedo rho "
           "sends rho E / pi to the camera), in the pictures' units per unit given intensity; "
           "the measured sphere is fitted on the pictures divided by it, so its weights are in "
           "units of the real irradiance (cook-torrance: kd = albedo / pi of its diffuse part; "
           "gltf-pbr: light_scale is then the irradiance's share the material returns, "
           "baseColor = pi diffuse / light_scale); its sigmas add the reference's (a weight "
           "scales with its channel's light_intensity, a scalar one with the channels' mean)"}};
}

}  // namespace

ReferenceSpec ParseReference(const std::string& text) {
  const size_t eq = text.rfind('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == text.size())
    throw UsageError("--reference: '" + text +
                     "': give K=ALBEDO (K the sphere's number in ctfit detect, or its circle "
                     "CX,CY,R; ALBEDO its diffuse albedo, e.g. 2=0.18)");
  const std::string which = text.substr(0, eq);
  ReferenceSpec spec;
  try {
    if (which.find(',') == std::string::npos) {
      const double k = ParseNumber(which, "--reference");
      if (k < 1 || k != std::floor(k) || k > 1000)
        throw UsageError("--reference: '" + which + "': the sphere's number is 1, 2, ...");
      spec.sphere = int(k);
    } else {
      const auto v = ParseNumbers(which, 3, "--reference");
      spec.circle = Circle{v[0], v[1], v[2]};
      spec.circle->Check();
    }
    spec.albedo = ParseRgb(text.substr(eq + 1), "--reference");
  } catch (const UsageError&) {
    throw;
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string(e.what()).rfind("--reference", 0) == 0
                         ? e.what()
                         : "--reference: " + std::string(e.what()));
  }
  if (!(spec.albedo.minCoeff() > 0.0) || spec.albedo.maxCoeff() > 1.0)
    throw UsageError("--reference: '" + text.substr(eq + 1) +
                     "': the albedo is a reflectance in (0, 1] (e.g. 0.18 for a grey card)");
  return spec;
}

ReferenceMeasurement MeasureReference(const ReferenceSpec& spec,
                                      const FitJobOptions& job,
                                      const Capture& capture,
                                      const FitJobLog& log) {
  ReferenceMeasurement out;
  out.spec = spec;
  out.circles = FindReference(spec, job, capture, log, &out.source);
  out.circle = out.circles.front().circle;
  out.confidence = out.circles.front().confidence;
  // The mask (if any) outlines the measured sphere, not the reference.
  Capture unmasked = capture;
  unmasked.mask = nullptr;
  unmasked.mask_image = nullptr;
  unmasked.mask_path.clear();
  const std::string label = capture.labels.front() + ": reference sphere (" + out.source + ")";
  FitResult r;
  try {
    const auto observations = CaptureObservations(unmasked, out.circles, {-1.0, job.fit_light});
    r = FitMaterial(observations, ReferenceFitOptions(job, false));
    out.model = "cook-torrance";
    if (r.usable && Matte(r)) {
      r = FitMaterial(observations, ReferenceFitOptions(job, true));
      out.model = "lambert";
    }
  } catch (const UsageError&) {
    throw;
  } catch (const std::invalid_argument& e) {
    throw FitFailure(label + ": " + e.what());
  }
  if (!r.usable || !r.converged || !r.covariance_ok)
    throw FitFailure(label + ": no converged fit with uncertainties (" + r.termination + ")");
  out.kd = r.material.kd;
  out.kd_covariance = Covariance(r).block<3, 3>(kParamKdR, kParamKdR);
  out.m = r.material.m;
  out.ks = r.material.ks[0];
  out.rmse = r.rmse;
  for (const std::string& w : r.warnings) out.warnings.push_back("reference sphere: " + w);
  const Eigen::Vector3d sigma = Sigmas(out.kd_covariance);
  for (int c = 0; c < 3; ++c) {
    if (!(out.kd[c] > 3.0 * sigma[c])) {
      char why[200];
      std::snprintf(why,
                    sizeof(why),
                    ": its %s diffuse weight is %.3g +- %.2g, not above zero: no light to measure",
                    kChannelNames[c],
                    out.kd[c],
                    sigma[c]);
      throw FitFailure(label + why);
    }
  }
  out.light = M_PI * out.kd.cwiseQuotient(spec.albedo);
  const Eigen::Vector3d inverse = out.kd.cwiseInverse();
  out.log_light_covariance = inverse.asDiagonal() * out.kd_covariance * inverse.asDiagonal();
  return out;
}

std::vector<DetectedSphere> ChooseMeasuredSpheres(const FitJobOptions& job,
                                                  const Capture& capture,
                                                  const ReferenceMeasurement& reference,
                                                  const ChoiceLog& log) {
  SphereChoice choice{
      job.circle, capture.mask_path, job.sphere, capture.mask_image, job.min_confidence, {}};
  const bool automatic = job.circle.empty() && capture.mask_path.empty() && job.sphere == 0;
  for (const DetectedSphere& r : reference.circles) choice.exclude.push_back(r.circle);
  std::vector<DetectedSphere> circles;
  try {
    circles = ChooseSpheres(choice, capture.labels, capture.images, log, job.detect_each);
  } catch (const FitFailure&) {
    if (!automatic) throw;
    throw UsageError(
        "--reference: no sphere found besides the reference; give the measured one with "
        "--circle, --mask or --sphere K");
  }
  for (size_t k = 0; k < circles.size(); ++k) {
    const Circle& r = reference.circles[k < reference.circles.size() ? k : 0].circle;
    if (CirclesOverlap(circles[k].circle, r))
      throw UsageError("--reference: the reference sphere " + CircleText(r) +
                       " is the measured one " + CircleText(circles[k].circle) +
                       "; choose the measured sphere with --sphere K, --circle or --mask");
  }
  return circles;
}

void CheckReferenceIsNotTheSphere(const FitJobOptions& job) {
  const ReferenceSpec spec = ParseReference(job.reference);
  if (spec.sphere > 0 && job.sphere == spec.sphere && job.circle.empty() && job.mask.empty())
    throw UsageError("--reference " + std::to_string(spec.sphere) + " and --sphere " +
                     std::to_string(job.sphere) + ": the reference is the measured sphere");
  if (spec.circle && !job.circle.empty()) {
    const auto v = ParseNumbers(job.circle, 3, "--circle");
    if (CirclesOverlap(*spec.circle, {v[0], v[1], v[2]}))
      throw UsageError(
          "--reference and --circle: the two circles overlap, so the reference is "
          "the measured sphere");
  }
}

Capture WithReferenceLight(const Capture& capture, const ReferenceMeasurement& reference) {
  Capture out = capture;
  out.intensities.resize(capture.images.size(), Eigen::Vector3d::Ones());
  for (Eigen::Vector3d& intensity : out.intensities)
    intensity = intensity.cwiseProduct(reference.light);
  return out;
}

MaterialVector AddReferenceUncertainty(const ReferenceMeasurement& reference, FitResult* result) {
  FitResult& r = *result;
  MaterialVector part{};
  if (!r.covariance_ok) return part;
  constexpr int n = kNumMaterialParameters;
  const MaterialVector value = r.material.ToVector();
  Eigen::Matrix<double, n, n> covariance = Covariance(r);
  std::array<std::optional<Eigen::Vector3d>, n> weights;
  for (int i = 0; i < n; ++i)
    if (r.sigma[size_t(i)] > 0.0)  // held weights stay exact
      weights[size_t(i)] = ChannelWeights(i, r.material.colored_specular, r.material.model);
  const Eigen::Matrix3d& log_l = reference.log_light_covariance;
  for (int i = 0; i < n; ++i) {
    if (!weights[size_t(i)]) continue;
    const Eigen::Vector3d& ai = *weights[size_t(i)];
    part[size_t(i)] = std::abs(value[size_t(i)]) * std::sqrt(ai.dot(log_l * ai));
    for (int j = 0; j < n; ++j)
      if (weights[size_t(j)])
        covariance(i, j) +=
            value[size_t(i)] * value[size_t(j)] * ai.dot(log_l * *weights[size_t(j)]);
  }
  for (int i = 0; i < n; ++i) r.sigma[size_t(i)] = std::sqrt(std::max(covariance(i, i), 0.0));
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double s = r.sigma[size_t(i)] * r.sigma[size_t(j)];
      if (s > 0.0) r.correlation(i, j) = covariance(i, j) / s;  // held slots keep theirs
    }
  // ks F scales like ks; a held ks leaves it exact.
  for (int c = 0; c < 3; ++c) {
    const int slot = r.material.colored_specular ? KsParameter(c) : kParamKs;
    if (!weights[size_t(slot)]) continue;
    const double rel = std::sqrt(weights[size_t(slot)]->dot(log_l * *weights[size_t(slot)]));
    r.specular_reflectance_sigma[c] =
        std::hypot(r.specular_reflectance_sigma[c], r.specular_reflectance[c] * rel);
  }
  return part;
}

std::string ReferenceSummary(const ReferenceMeasurement& reference) {
  const Eigen::Vector3d rel = Sigmas(reference.log_light_covariance);
  char line[400];
  std::snprintf(line,
                sizeof(line),
                "reference %s at %s, albedo (%.3g, %.3g, %.3g), fitted as %s: light intensity "
                "(%.4g, %.4g, %.4g) +- (%.2g, %.2g, %.2g)%%; the measured weights come out "
                "absolute",
                reference.source.c_str(),
                CircleText(reference.circle).c_str(),
                reference.spec.albedo[0],
                reference.spec.albedo[1],
                reference.spec.albedo[2],
                reference.model.c_str(),
                reference.light[0],
                reference.light[1],
                reference.light[2],
                100 * rel[0],
                100 * rel[1],
                100 * rel[2]);
  return line;
}

std::vector<std::string> ReferenceWarnings(const ReferenceMeasurement& reference,
                                           const FitResult& measured) {
  std::vector<std::string> warnings = reference.warnings;
  // The measured fit's rmse is per unit of light; in the pictures' units:
  const double measured_rmse = measured.rmse * reference.light.mean();
  if (measured_rmse > 0.0 && reference.rmse > kReferenceMisfitRatio * measured_rmse) {
    char line[320];
    std::snprintf(line,
                  sizeof(line),
                  "reference sphere: its fit leaves residuals %.1fx the measured sphere's, so it "
                  "is not the matte ball --reference assumes; the absolute scale may be off "
                  "beyond its sigma",
                  reference.rmse / measured_rmse);
    warnings.push_back(line);
  }
  return warnings;
}

void AddReferenceToDocument(const ReferenceMeasurement& reference,
                            const MaterialVector& part,
                            const Material& material,
                            json* document) {
  json& j = *document;
  j["reference"] = ReferenceJson(reference);
  j["model"]["conventions"]["light_intensity"] =
      "absolute: pixel values divided by each light's RGB intensity as the reference sphere of "
      "known albedo measured it (the reference block), so kd = albedo / pi and Is = 1 is the "
      "real irradiance";
  json& parts = j["fit"]["uncertainty_parts"];
  parts["reference"] = ParameterValuesJson(part, material.colored_specular, material.model);
  parts["rule"] =
      "sigma^2 = noise^2 + geometry^2 + reference^2: pixel noise scaled by the residual "
      "variance, plus the circle's and given lights' uncertainty carried through the fit's "
      "Jacobian, plus the reference sphere's light intensity (each weight scales with it)";
}

}  // namespace ctfit
