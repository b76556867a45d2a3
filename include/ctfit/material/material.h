#pragma once
// A material: the parameters ctfit fits and renders, by name, and their
// vector in the slots of its model (brdf/models.h: Cook-Torrance, whose names
// the fields below carry, or glTF PBR, whose roughness, ior, light scale and
// diffuse weight take the same slots, brdf/gltf_pbr.h).

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "ctfit/brdf/cook_torrance_model.h"
#include "ctfit/brdf/models.h"

namespace ctfit {

using MaterialVector = std::array<double, kNumMaterialParameters>;

// Names used in JSON and on the command line: m, eta, ks_r, kd_r, kd_g, kd_b,
// ambient_r, ambient_g, ambient_b, ks_g, ks_b. With scalar ks (the default)
// the three ks slots are one parameter, named "ks" (the ks_r slot).
// gltf-pbr's: roughness, ior, light_scale, diffuse_r, ... (gltf_pbr.h);
// cook-torrance-2's: m1, eta, ks1, kd_r, ..., m2, ks2 (cook_torrance_2_model.h).
// "" for a slot the model does not use.
const char* MaterialParameterName(int index,
                                  bool colored_specular = true,
                                  ModelKind model = ModelKind::kCookTorrance);
// "ks" (gltf-pbr: "light_scale", cook-torrance-2: "ks1") names the ks_r slot.
std::optional<int> MaterialParameterFromName(const std::string& name,
                                             ModelKind model = ModelKind::kCookTorrance);
// True for a slot that is not a parameter of its own: the ks_g and ks_b slots
// of a scalar-ks material (copies of ks_r), and the slots its model does not
// use (a one-lobe model's second lobe).
inline bool IsNotAParameter(int index,
                            bool colored_specular,
                            ModelKind model = ModelKind::kCookTorrance) {
  return (!colored_specular && (index == kParamKsG || index == kParamKsB)) ||
         !ModelUsesSlot(model, index);
}

// The parameters as the JSON's `parameters` and the summaries name them: m,
// eta, ks (the ks_r slot, or ks_r, ks_g, ks_b with per-channel ks), kd and
// ambient (three slots each, r, g, b); cook-torrance-2 adds m2 and ks2.
struct ParameterGroup {
  const char* name;
  std::vector<int> slots;
};
std::vector<ParameterGroup> ParameterGroups(bool colored_specular,
                                            ModelKind model = ModelKind::kCookTorrance);

// The model's domains (its Parameter(slot)).
double MaterialLowerBound(int index, ModelKind model = ModelKind::kCookTorrance);
double MaterialUpperBound(int index, ModelKind model = ModelKind::kCookTorrance);  // +inf: none

struct Material {
  // Which model the slots below belong to. For gltf-pbr: m is the roughness,
  // eta the ior, ks (scalar) the light scale E, kd the diffuse weight
  // E baseColor / pi (gltf_pbr.h).
  ModelKind model = ModelKind::kCookTorrance;
  double m = 0.3;
  double eta = 1.5;
  // Specular weight per channel. With colored_specular false (the default)
  // the three entries are equal, one scalar ks, and the JSON writes a
  // number; with it (--colored-specular, for metals) they may differ.
  Eigen::Vector3d ks{0.5, 0.5, 0.5};
  bool colored_specular = false;
  Eigen::Vector3d kd{0.5, 0.5, 0.5};
  Eigen::Vector3d ambient{0.0, 0.0, 0.0};
  // cook-torrance-2's haze lobe: its RMS slope and its weight ks2 (ks above
  // is then the core's weight ks1; Cook and Torrance's ks = ks1 + ks2 and
  // w2 = ks2 / ks). 0 (unused) for the one-lobe models.
  double m2 = 0.0;
  double ks2 = 0.0;
  FresnelAngle fresnel_angle = FresnelAngle::kIncidence;

  MaterialVector ToVector() const;
  // With colored_specular false, ks is taken from the ks_r slot for all
  // channels.
  static Material FromVector(const MaterialVector& p,
                             FresnelAngle angle,
                             bool colored_specular = false,
                             ModelKind model = ModelKind::kCookTorrance);
  // One number for ks where a single one is wanted (summaries, exports'
  // scalar fits): the Rec. 709 luminance of the per-channel weights, which is
  // ks itself when they are equal; for cook-torrance-2, Cook and Torrance's
  // ks = ks1 + ks2.
  double ks_luminance() const;
  void SetScalarKs(double value) {
    ks.setConstant(value);
    colored_specular = false;
  }
  // A material with one scalar ks, for examples, tests and benchmarks.
  static Material Plastic(double m,
                          double eta,
                          double ks,
                          const Eigen::Vector3d& kd,
                          const Eigen::Vector3d& ambient = Eigen::Vector3d::Zero());
  // Throws std::invalid_argument naming the parameter unless every value is
  // finite and within the bounds above.
  void Check() const;
};

// "0.3", or "(0.9,0.6,0.4)" for colored specular: ks for one-line summaries
// and provenance strings, to `digits` significant digits.
std::string FormatKs(const Material& material, int digits = 4);

// The material's terms at one surface point under a unit light, for code
// that treats every model alike: what kd weights (diffuse, per unit kd), and
// the whole specular part per channel, weights included (ks S for
// Cook-Torrance, ks1 S(m1) + ks2 S(m2) for cook-torrance-2).
struct ShadingTerms {
  double diffuse = 0.0;
  Eigen::Vector3d specular = Eigen::Vector3d::Zero();
};
ShadingTerms MaterialTerms(const Material& material, const ShadingCosines<double>& c);
// The same with the material's slots (material.ToVector()) built once by the
// caller, for loops over pixels.
ShadingTerms MaterialTerms(const Material& material,
                           const MaterialVector& slots,
                           const ShadingCosines<double>& c);

// Evaluates the model with doubles at one surface point: RGB linear value.
Eigen::Vector3d ShadeMaterial(const Material& material,
                              const Eigen::Vector3d& n,
                              const Eigen::Vector3d& l,
                              const Eigen::Vector3d& light_intensity);

}  // namespace ctfit
