#pragma once
// Converting a ctfit material to the parameters of other renderers' models.
//
// ctfit's BRDF (docs/conventions.md, "Exports"): with a light of irradiance
// Is at normal incidence, I = kd (n.l) Is + ks S Is, so
//   f_ctfit(l, v) = kd + ks F D G / ((n.l)(n.v)),  D = exp(-tan^2/m^2)/(m^2 cos^4)
// against the usual normalized microfacet BRDF
//   f = rho/pi + k F D_n G / (4 (n.l)(n.v)),       D_n = D / pi,
// hence two exact constant factors: albedo rho = pi kd, specular k = 4 pi ks.
// What is not exact - GGX instead of Beckmann, Smith instead of Blinn's G,
// Schlick instead of exact Fresnel, Fresnel at v.h instead of n.l, a diffuse
// layer dimmed by the specular one - is fitted: the target's parameters
// minimise the squared difference of f (n.l)(n.v) over a fixed set of direction
// pairs on the hemisphere, and the relative RMS difference that remains is
// reported with the export.

#include <Eigen/Core>
#include <string>

#include "ctfit/material/material.h"

namespace ctfit {

// The families of target models (their formulas: TargetReflectance in
// conversion.cc, from brdf/ggx.h, smith.h, schlick.h and fresnel.h; and
// docs/conventions.md).
enum class TargetModel {
  // glTF 2.0 pbrMetallicRoughness + KHR_materials_ior/_specular: GGX, Smith, Schlick.
  kGltf,
  // MaterialX standard_surface, Blender Principled: GGX, Smith, exact dielectric F.
  kStandardSurface,
  // Mitsuba 3 roughplastic: Beckmann (alpha = m), Smith, exact dielectric F.
  kRoughPlastic,
};

const char* TargetModelName(TargetModel t);

struct TargetParameters {
  TargetModel model = TargetModel::kGltf;
  double alpha = 0.1;  // microfacet alpha (GGX: roughness^2; Beckmann: RMS slope)
  // The renderer's roughness slider: sqrt(alpha) for GGX, alpha for Beckmann.
  double roughness = 0.3;
  double ior = 1.5;       // = eta
  double f0 = 0.04;       // ((ior - 1)/(ior + 1))^2 (FresnelNormalIncidence)
  double specular = 1.0;  // the specular layer's scale k (1 = physical; glTF: specularFactor
                          // up to 1, beyond it specularColorFactor)
  Eigen::Vector3d albedo{0.5, 0.5, 0.5};  // diffuse albedo (base color), linear
  // Per-channel factor on the specular layer: ks / ks's Rec. 709 luminance
  // for a material with colored specular, (1, 1, 1) for scalar ks. The
  // scalar parameters above are fitted to the luminance material; the tint
  // then scales each channel's layer, as ks_c does in ctfit's model.
  Eigen::Vector3d specular_tint{1.0, 1.0, 1.0};
  double mismatch = 0.0;             // MeasureMismatch against ctfit's BRDF (100000 pairs, seed 1)
  double exact_albedo_factor = 0.0;  // pi: rho = pi kd before any fitting
  double exact_specular_factor = 0.0;  // 4 pi: k = 4 pi ks before any fitting
};

// Fits the target's free parameters to `material` (ambient is not part of a
// BRDF and is left out). Deterministic.
TargetParameters ConvertMaterial(const Material& material, TargetModel target);

// The target BRDF times n.l (linear RGB), and ctfit's, for a local frame with
// n = +z; exposed for tests that check the stated mismatch.
Eigen::Vector3d TargetReflectance(const TargetParameters& p,
                                  const Eigen::Vector3d& l,
                                  const Eigen::Vector3d& v);
Eigen::Vector3d CtfitReflectance(const Material& material,
                                 const Eigen::Vector3d& l,
                                 const Eigen::Vector3d& v);

// Relative RMS difference sqrt(sum |t - c|^2 / sum |c|^2) of the two
// BRDFs as f (n.l)(n.v) (RGB; the flux between the pair's solid angles, so
// grazing views, where Cook-Torrance's 1/(n.v) diverges, do not rule it) over `count` seeded
// direction pairs: l uniform on the hemisphere, v uniform for half the pairs and within about 2
// alpha of the mirror direction for the other half (where the lobe is), alpha = m.
double MeasureMismatch(const Material& material,
                       const TargetParameters& p,
                       int count,
                       unsigned seed);

}  // namespace ctfit
