#pragma once
// A reference sphere of known diffuse albedo beside the measured one, in the
// same pictures (`fit --reference K=ALBEDO`), makes kd, ks and ambient
// absolute. ctfit's kd is what a pixel facing the light takes per unit of the
// light's intensity (docs/conventions.md); a Lambertian surface of albedo rho
// (its hemispherical reflectance) sends rho E / pi toward the camera under
// irradiance E. So the reference's fitted kd_c measures the light's intensity
// in the pictures' units, L_c = pi kd_c / rho_c (the irradiance times the
// camera's gain, per channel: its colour too). Dividing the pictures by L
// instead of the given intensities puts the measured material in units where
// kd = rho / pi of its own diffuse part and Is = 1 is the real irradiance.

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "ctfit/app/fit_job.h"
#include "ctfit/app/sphere_choice.h"
#include "ctfit/fit/fit_material.h"
#include "ctfit/geometry/sphere.h"

namespace ctfit {

// --reference's value: which sphere ("K", 1-based among the detected ones as
// `ctfit detect` lists them, or its circle "CX,CY,R" in pixels) and its
// diffuse albedo in (0, 1], one number for a grey ball or "R,G,B".
struct ReferenceSpec {
  int sphere = 0;                // 1-based detected sphere; 0 when `circle` is given
  std::optional<Circle> circle;  // given in pixels
  Eigen::Vector3d albedo = Eigen::Vector3d::Ones();
};

// Parses "K=ALBEDO" or "CX,CY,R=ALBEDO"; throws UsageError naming
// --reference and what is wrong.
ReferenceSpec ParseReference(const std::string& text);

// What the reference sphere measured.
struct ReferenceMeasurement {
  ReferenceSpec spec;
  std::vector<DetectedSphere> circles;  // where it was fitted, per image
  Circle circle;                        // the first image's, px
  double confidence = 0.0;  // the detection's or, for a given circle, its shading evidence's
  std::string source;       // "detected sphere 2", "--reference circle"
  // Its fitted kd per unit of the given intensities, with covariance.
  Eigen::Vector3d kd = Eigen::Vector3d::Zero();
  Eigen::Matrix3d kd_covariance = Eigen::Matrix3d::Zero();
  double rmse = 0.0;         // of its fit, in the pictures' units per unit given intensity
  double m = 0.0, ks = 0.0;  // its fitted specular, for the record
  std::string model;         // "cook-torrance", or "lambert" for a matte ball (ks held at 0)
  std::vector<std::string> warnings;  // its fit's, "reference sphere: ..."
  // L_c = pi kd_c / albedo_c: the light's intensity in the pictures' units
  // per unit of the given intensity, and the covariance of log L.
  Eigen::Vector3d light = Eigen::Vector3d::Ones();
  Eigen::Matrix3d log_light_covariance = Eigen::Matrix3d::Zero();
};

// Fits the reference sphere in `capture` (all its images, their lights and
// given intensities, no mask) with the lecture's model and nothing held (or,
// for a matte ball whose ks runs to 0 and leaves m and eta undetermined,
// with ks held at 0), and derives L. Throws UsageError (a
// bad sphere number), FitFailure (no sphere there, or no usable fit), as FitCapture does.
ReferenceMeasurement MeasureReference(const ReferenceSpec& spec,
                                      const FitJobOptions& job,
                                      const Capture& capture,
                                      const FitJobLog& log);

// Throws UsageError where the options make the reference the measured
// sphere (--sphere K with --reference K, overlapping circles): before any
// image is read.
void CheckReferenceIsNotTheSphere(const FitJobOptions& job);

// The measured sphere's circles: the job's --circle, --mask or --sphere, or
// the best detected sphere that is not the reference. Throws UsageError when
// none is found besides the reference, or the chosen one is the reference.
std::vector<DetectedSphere> ChooseMeasuredSpheres(const FitJobOptions& job,
                                                  const Capture& capture,
                                                  const ReferenceMeasurement& reference,
                                                  const ChoiceLog& log);

// The capture with each image's intensities multiplied by L: what the
// measured sphere is then fitted on.
Capture WithReferenceLight(const Capture& capture, const ReferenceMeasurement& reference);

// L's uncertainty carried into the fitted material: every weight (kd_c,
// ambient_c, ks per channel or scalar, ks2) scales with its channel's L (a
// scalar weight with the channels' mean), so its covariance gains
// p_i p_j a_i^T Cov(log L) a_j; sigma and correlation are updated together,
// held weights (sigma 0) stay exact. Returns each slot's reference part of
// sigma (sigma^2 = noise^2 + geometry^2 + reference^2).
MaterialVector AddReferenceUncertainty(const ReferenceMeasurement& reference, FitResult* result);

// Records the reference in the fit's document: its "reference" block, the
// absolute light_intensity convention, and the sigmas' reference part
// (`part`, from AddReferenceUncertainty) in fit.uncertainty_parts.
void AddReferenceToDocument(const ReferenceMeasurement& reference,
                            const MaterialVector& part,
                            const Material& material,
                            nlohmann::ordered_json* document);

// The one line `fit` prints about it.
std::string ReferenceSummary(const ReferenceMeasurement& reference);

// Its warnings for the measured fit's JSON: its own fit's, and one where its
// residuals are more than twice the measured sphere's (the same camera's
// noise), so it is not the matte ball assumed.
std::vector<std::string> ReferenceWarnings(const ReferenceMeasurement& reference,
                                           const FitResult& measured);

}  // namespace ctfit
