#pragma once
// A Cook-Torrance material: the parameters ctfit fits and renders.

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>

#include "ctfit/brdf/cook_torrance.h"

namespace ctfit {

// Offsets into the material parameter block the fitter optimises.
enum MaterialParameter : int {
  kParamM = 0,     // RMS slope m, unitless
  kParamEta,       // relative refractive index eta
  kParamKs,        // specular weight ks (one scalar for all channels)
  kParamKdR,       // diffuse weight kd, red; green and blue follow
  kParamKdG,
  kParamKdB,
  kParamAmbientR,  // ambient term, red; green and blue follow
  kParamAmbientG,
  kParamAmbientB,
  kNumMaterialParameters,
};

using MaterialVector = std::array<double, kNumMaterialParameters>;

// Names used in JSON and on the command line: m, eta, ks, kd_r, kd_g, kd_b,
// ambient_r, ambient_g, ambient_b.
const char* MaterialParameterName(int index);
std::optional<int> MaterialParameterFromName(const std::string& name);

// Bounds the fitter keeps parameters within (issue 2 / docs/material-json.md).
inline constexpr double kMinRoughness = 0.005;
inline constexpr double kMaxRoughness = 2.0;
inline constexpr double kMinEta = 1.01;
inline constexpr double kMaxEta = 100.0;
double MaterialLowerBound(int index);
double MaterialUpperBound(int index);  // +inf where unbounded

struct Material {
  double m = 0.3;
  double eta = 1.5;
  double ks = 0.5;
  Eigen::Vector3d kd{0.5, 0.5, 0.5};
  Eigen::Vector3d ambient{0.0, 0.0, 0.0};
  FresnelAngle fresnel_angle = FresnelAngle::kIncidence;

  MaterialVector ToVector() const;
  static Material FromVector(const MaterialVector& p, FresnelAngle angle);
  // Throws std::invalid_argument naming the parameter unless every value is
  // finite and within the bounds above.
  void Check() const;
};

// Evaluates the model with doubles at one surface point: RGB linear value.
Eigen::Vector3d ShadeMaterial(const Material& material,
                              const Eigen::Vector3d& n,
                              const Eigen::Vector3d& l,
                              const Eigen::Vector3d& light_intensity);

}  // namespace ctfit
