#pragma once
// The glTF 2.0 metallic-roughness BRDF exactly as the specification writes it
// (Appendix B, "BRDF Implementation", with KHR_materials_ior and
// KHR_materials_specular), and the form ctfit fits (GltfPbrModel): the model
// three.js, Babylon.js, Filament and Blender's glTF importer render, so that a
// material fitted with it is that renderer's material, not a conversion.
//
// Appendix B, for unit vectors n, l, v and h = normalize(l + v):
//   specular_brdf = D V                      (D GGX, V height-correlated Smith;
//                                             ggx.h, smith.h), alpha = roughness^2
//   fresnel_w     = (1 - |v.h|)^5
//   f0_dielectric = min(((ior - 1)/(ior + 1))^2 specularColor, 1) specular
//   F_dielectric  = f0_dielectric + (specular - f0_dielectric) fresnel_w
//   dielectric    = F_dielectric specular_brdf + (1 - max(F_dielectric)) baseColor/pi
//   metal         = (baseColor + (1 - baseColor) fresnel_w) specular_brdf
//   f             = (1 - metallic) dielectric + metallic metal
// (KHR_materials_specular, "Implementation", with KHR_materials_ior's ior.)
// The BRDF is per unit solid angle: under a light of irradiance E at normal
// incidence a pixel takes E f (n.l).

#include <Eigen/Core>
#include <array>
#include <limits>

#include "ctfit/brdf/cook_torrance.h"
#include "ctfit/brdf/cook_torrance_model.h"
#include "ctfit/brdf/fresnel.h"
#include "ctfit/brdf/ggx.h"
#include "ctfit/brdf/model.h"
#include "ctfit/brdf/schlick.h"
#include "ctfit/brdf/smith.h"

namespace ctfit {

// The inputs of a glTF material (factors; no textures), linear RGB.
struct GltfPbrInputs {
  Eigen::Vector3d base_color{1, 1, 1};      // baseColorFactor, [0, 1]
  double metallic = 1.0;                    // metallicFactor, [0, 1]
  double roughness = 1.0;                   // roughnessFactor, [0, 1]
  double ior = 1.5;                         // KHR_materials_ior, >= 1
  double specular = 1.0;                    // KHR_materials_specular specularFactor, [0, 1]
  Eigen::Vector3d specular_color{1, 1, 1};  // specularColorFactor, >= 0
};

// The GGX alpha of a glTF roughness; Appendix B warns alpha = 0 is singular,
// so it is kept at 1e-4 or more (a roughness of 0.01).
template <typename T>
T GltfAlpha(const T& roughness) {
  const T alpha = roughness * roughness;
  return alpha > T(1e-4) ? alpha : T(1e-4);
}

// D V of Appendix B's specular_brdf, in 1/sr; 0 where the light or the view is
// below the surface.
template <typename T>
T GltfSpecularBrdf(const ShadingCosines<T>& c, const T& alpha) {
  if (c.n_dot_l <= T(0.0) || c.n_dot_v <= T(0.0) || c.n_dot_h <= T(0.0)) return T(0.0);
  return GgxD(c.n_dot_h, alpha) * SmithGgxVisibilityHeightCorrelated(c.n_dot_l, c.n_dot_v, alpha);
}

// f (n.l) per channel, linear RGB, for the cosines of one surface point.
inline Eigen::Vector3d GltfPbrReflectance(const GltfPbrInputs& in,
                                          const ShadingCosines<double>& c) {
  if (c.n_dot_l <= 0 || c.n_dot_v <= 0) return Eigen::Vector3d::Zero();
  const double vh = c.v_dot_h < 0 ? -c.v_dot_h : c.v_dot_h;
  const double x = 1.0 - (vh > 1.0 ? 1.0 : vh);
  const double w = x * x * x * x * x;  // fresnel_w
  const double specular_brdf = GltfSpecularBrdf(c, GltfAlpha(in.roughness));
  const Eigen::Vector3d f0 =
      (FresnelNormalIncidence(in.ior) * in.specular_color).cwiseMin(1.0) * in.specular;
  const Eigen::Vector3d fresnel = f0 + (Eigen::Vector3d::Constant(in.specular) - f0) * w;
  const Eigen::Vector3d dielectric =
      fresnel * specular_brdf + (1.0 - fresnel.maxCoeff()) * in.base_color / M_PI;
  const Eigen::Vector3d metal =
      (in.base_color + (Eigen::Vector3d::Ones() - in.base_color) * w) * specular_brdf;
  return ((1.0 - in.metallic) * dielectric + in.metallic * metal) * c.n_dot_l;
}

// The glTF dielectric as ctfit fits it (model.h): metallic 0, specularFactor 1,
// specularColorFactor white - the glTF defaults, which a photograph of a
// dielectric sphere under white light cannot tell apart from other splits of
// the same highlight. Under a light of irradiance E (the light's power and the
// camera's exposure, which a photograph does not separate),
//   I_c = ambient_c + kd_c b_diffuse + E b_specular,
//   b_diffuse  = (1 - F) max(n.l, 0)          (kd_c = E baseColor_c / pi)
//   b_specular = F D V max(n.l, 0)             (F = Schlick at v.h, F0 from ior)
// in the slots of Cook-Torrance's vector: roughness in the m slot, ior in the
// eta slot, E in the ks slot, so baseColor_c = pi kd_c / E. kd keeps its
// meaning (the diffuse weight of a pixel facing the light, before the Fresnel
// loss), so ctfit's start, bounds and sigmas serve both models.
struct GltfPbrModel {
  static constexpr const char* kName = "gltf-pbr";
  static constexpr int kNumParameters = kNumSingleLobeSlots;

  static constexpr double kMinRoughness = 0.03;  // alpha 9e-4
  static constexpr double kMaxRoughness = 1.0;   // glTF's range

  static constexpr ParameterInfo Parameter(int slot) {
    constexpr double kInf = std::numeric_limits<double>::infinity();
    constexpr ParameterInfo kSlots[kNumSingleLobeSlots] = {
        {"roughness", kMinRoughness, kMaxRoughness},
        {"ior", kMinEta, kMaxEta},
        {"light_scale", 0.0, kInf},
        {"diffuse_r", 0.0, kInf},
        {"diffuse_g", 0.0, kInf},
        {"diffuse_b", 0.0, kInf},
        {"ambient_r", 0.0, kInf},
        {"ambient_g", 0.0, kInf},
        {"ambient_b", 0.0, kInf},
        // Unused: glTF's dielectric highlight is white (the fit holds them
        // equal to light_scale, as scalar ks is held).
        {"light_scale_g", 0.0, kInf},
        {"light_scale_b", 0.0, kInf},
    };
    return slot < kNumParameters ? kSlots[slot] : kUnusedSlot;
  }

  // glTF's Fresnel always takes v.h; the setting is Cook-Torrance's and is
  // ignored here (the JSON records fresnel_angle "half").
  using Settings = FresnelAngle;

  static constexpr int kNumBasis = 2;
  static constexpr int kDiffuseTerm = 0;
  static constexpr int kSpecularTerm = 1;

  // Schlick's F at cosine c with F0 from ior (the dielectric Fresnel of
  // Appendix B with KHR_materials_ior).
  template <typename T>
  static T Fresnel(const T& cosine, const T& ior) {
    return SchlickFresnel(FresnelNormalIncidence(ior), cosine);
  }

  template <typename T>
  static std::array<T, kNumBasis> Basis(const ShadingCosines<T>& c, const T* p, Settings) {
    const T lit = DiffuseCosine(c);
    const T f = Fresnel(c.v_dot_h, p[kParamEta]);
    return {(T(1.0) - f) * lit, f * GltfSpecularBrdf(c, GltfAlpha(p[kParamM])) * lit};
  }
  static constexpr int OffsetSlot(int channel) { return kParamAmbientR + channel; }
  static constexpr int BasisSlot(int term, int channel, bool) {
    return term == kDiffuseTerm ? kParamKdR + channel : kParamKs;
  }
  // Both terms carry F(ior); the specular one roughness too.
  static constexpr bool DependsOnNonlinear(int) { return true; }
  static constexpr int kNumNonlinear = 2;
  static constexpr int NonlinearSlot(int j) { return j == 0 ? kParamM : kParamEta; }
  // What the light scale weights (the amplitude parameterization's term).
  static constexpr bool IsSpecularTerm(int term) { return term == kSpecularTerm; }
  // (1 - F(v.h)) n.l is linear in n under one light (v.h is the same at
  // every pixel of an orthographic view); F D V n.l is not.
  static constexpr bool LinearInNormal(int term) { return term == kDiffuseTerm; }

  // The factors of the start's grid scan (fit/initialize.cc): the diffuse
  // term at ior, and the specular term as F(ior) times a factor of roughness.
  static double ScanDiffuse(const ShadingCosines<double>& c, double ior, Settings) {
    return (1.0 - Fresnel(c.v_dot_h, ior)) * DiffuseCosine(c);
  }
  static double ScanFresnel(const ShadingCosines<double>& c, double ior, Settings) {
    return Fresnel(c.v_dot_h, ior);
  }
  static double ScanLobe(const ShadingCosines<double>& c, double roughness) {
    return GltfSpecularBrdf(c, GltfAlpha(roughness)) * DiffuseCosine(c);
  }
};

// The glTF inputs of a fitted GltfPbrModel vector: baseColor = pi kd / E,
// metallic 0, specular 1, white specular color. E = 0 (no highlight) leaves
// the base color undetermined: it is returned as pi kd (E taken as 1).
inline GltfPbrInputs GltfInputsOfSlots(const double* p) {
  GltfPbrInputs in;
  const double e = p[kParamKs] > 0 ? p[kParamKs] : 1.0;
  in.base_color = Eigen::Vector3d(p[kParamKdR], p[kParamKdG], p[kParamKdB]) * (M_PI / e);
  in.metallic = 0.0;
  in.roughness = p[kParamM];
  in.ior = p[kParamEta];
  in.specular = 1.0;
  in.specular_color = Eigen::Vector3d::Ones();
  return in;
}

}  // namespace ctfit
