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
// layer dimmed by the specular one - is fitted, on what a user sees: the
// pixels of an orthographic picture of the sphere under the fit's own lights.
// The target's alpha, its specular weight k and one factor on the albedo (one
// for all channels, so the hue is kept) minimise the squared difference of the
// two pictures, and the relative RMS difference that remains is reported.
//
// Scale: a photo fixes kd Is and ks Is, not kd and ks (its exposure and the
// light's power are unknown), and the targets' inputs end at 1 (base color,
// specular weight). So the converted reflectances are divided by one scale
// for all channels and both layers, the smallest that brings them into range
// (or the user's, --albedo-scale): the file renders the fit's picture under a
// light `scale` times as bright. No channel is ever clamped on its own.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "ctfit/material/material.h"

namespace ctfit {

// The families of target models (their formulas: TargetReflectance in
// conversion.cc, from brdf/ggx.h, smith.h, schlick.h and fresnel.h; and
// docs/conventions.md).
enum class TargetModel {
  // glTF 2.0 pbrMetallicRoughness + KHR_materials_ior/_specular: GGX, Smith, Schlick.
  kGltf,
  // MaterialX standard_surface: GGX, Smith, exact dielectric F.
  kStandardSurface,
  // Mitsuba 3 roughplastic: Beckmann (alpha = m), Smith, exact dielectric F.
  kRoughPlastic,
  // Blender 3.4's Principled BSDF v1 as Cycles evaluates it
  // (blender_principled.h): Burley diffuse, not dimmed by the specular; GGX
  // with separable Smith; Fresnel from Specular alone (F0 = 0.08 Specular,
  // rising to 1 at grazing). The specular weight k sets F0 = k F0(eta).
  kBlenderPrincipled,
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
  // Blender: a material with per-channel ks (a metal) goes through Metallic
  // 1 with Base Color = k F0 x tint, the coloured F0 of its highlight, and
  // Specular setting the Fresnel's rise at eta (Specular = F0 / 0.08); its
  // diffuse, which Metallic 1 leaves out, is what that costs (in mismatch).
  bool metallic = false;
  // The file's values are the converted material's divided by `scale` (1:
  // already in range); the file under a light `scale` times as bright
  // renders ctfit's picture.
  double scale = 1.0;
  bool scale_by_hand = false;  // --albedo-scale, not the automatic one
  // Relative RMS difference of the pictures (MeasureMismatch: the written
  // values, times the scale, against ctfit's), over `mismatch_lights` lights.
  double mismatch = 0.0;
  int mismatch_lights = 0;
  // The exact constant factors' mismatch (alpha = m, k = 4 pi ks, rho = pi kd);
  // when it is lower than the fit's, the exact factors are what is written.
  double exact_mismatch = 0.0;
  bool exact_factors_kept = false;
  double exact_albedo_factor = 0.0;    // pi: rho = pi kd before any fitting
  double exact_specular_factor = 0.0;  // 4 pi: k = 4 pi ks before any fitting
};

// What a conversion is judged on, and its scale.
struct ConversionOptions {
  // Directions toward the lights, camera frame (the fit's own); empty: the
  // five of DefaultConversionLights.
  std::vector<Eigen::Vector3d> lights;
  // > 0: divide the reflectances by this (the user's exposure, --albedo-scale)
  // instead of the automatic scale; a value that leaves any input above 1 is
  // refused (std::invalid_argument naming the smallest that fits).
  double scale = 0.0;
};

// Frontal, and four 35 degrees off it: a material judged without its lights.
std::vector<Eigen::Vector3d> DefaultConversionLights();

// Fits the target's free parameters to `material` (ambient is not part of a
// BRDF and is left out), then scales them into range. Deterministic.
TargetParameters ConvertMaterial(const Material& material,
                                 TargetModel target,
                                 const ConversionOptions& options = {});

// The target BRDF times n.l (linear RGB), and ctfit's, for a local frame with
// n = +z; exposed for tests that check the stated mismatch.
Eigen::Vector3d TargetReflectance(const TargetParameters& p,
                                  const Eigen::Vector3d& l,
                                  const Eigen::Vector3d& v);
Eigen::Vector3d CtfitReflectance(const Material& material,
                                 const Eigen::Vector3d& l,
                                 const Eigen::Vector3d& v);

// Relative RMS difference sqrt(sum |t - c|^2 / sum |c|^2) (RGB) of two
// pictures of the sphere, orthographic, `radius` pixels, one per light: c
// ctfit's, t the target's at p times p.scale. Pixel centres on the disc
// (pixel area is the weight: the picture a user compares).
double MeasureMismatch(const Material& material,
                       const TargetParameters& p,
                       const std::vector<Eigen::Vector3d>& lights,
                       double radius);

}  // namespace ctfit
