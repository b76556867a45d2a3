#pragma once
// The convention choices ctfit makes, written down once. Every JSON ctfit
// writes records them (material_json.cc), and docs/conventions.md explains them.

#include <string>

#include "ctfit/brdf/cook_torrance_model.h"

namespace ctfit {

inline constexpr const char* kModelName = CookTorranceModel::kName;
inline constexpr const char* kDistributionName = "beckmann";
inline constexpr const char* kGeometryTermName = "blinn";
inline constexpr const char* kFresnelName = "dielectric-exact";
inline constexpr const char* kModelFormula =
    "I = ambient + kd*max(n.l,0) + ks*Is*S; S = F*D*G/(n.v) (no 1/pi, no 4); "
    "D = exp(-(tan(d)/m)^2)/(m^2 cos^4 d) (Beckmann without 1/pi, D(0)=1/m^2); "
    "G = min(1, 2(n.h)(n.l)/(h.l), 2(n.h)(n.v)/(h.l)) (Blinn); "
    "F = exact unpolarized dielectric Fresnel of eta at c (c = n.l for fresnel_angle "
    "'incidence', c = v.h for 'half'); Is = 1 (pixels divided by the light's intensity)";
// The cook-torrance-2 model's (brdf/cook_torrance_2_model.h): the lecture's
// terms with two Beckmann lobes.
inline constexpr const char* kTwoLobeDistributionName =
    "beckmann mixture w1 D(m1) + w2 D(m2), w1 + w2 = 1 (Cook & Torrance 1982, sec. 4.1)";
inline constexpr const char* kTwoLobeModelFormula =
    "I = ambient + kd*max(n.l,0) + Is*(ks1*S(m1) + ks2*S(m2)); S(m) = F*D(m)*G/(n.v) as in "
    "cook-torrance (no 1/pi, no 4, Beckmann without 1/pi, Blinn G, exact dielectric F at c); "
    "the paper's ks = ks1 + ks2 and weights w1 = ks1/ks, w2 = ks2/ks; the core m1 is the "
    "narrower lobe; Is = 1 (pixels divided by the light's intensity)";
// The gltf-pbr model's terms (brdf/gltf_pbr.h).
inline constexpr const char* kGltfDistributionName = "ggx (trowbridge-reitz), alpha = roughness^2";
inline constexpr const char* kGltfGeometryTermName = "smith, height-correlated (glTF Appendix B)";
inline constexpr const char* kGltfFresnelName = "schlick at v.h, F0 = ((ior-1)/(ior+1))^2";
inline constexpr const char* kGltfModelFormula =
    "I = ambient + E*f*max(n.l,0); f = glTF 2.0 Appendix B with metallic 0, specularFactor 1, "
    "specularColorFactor 1: f = (1-F)*baseColor/pi + F*D*V; diffuse = E*baseColor/pi, "
    "E = light_scale (the light's irradiance times the camera's gain; pixels divided by the "
    "light's intensity first)";
inline constexpr const char* kPixelConvention =
    "pixel (col,row) centre at (col+0.5,row+0.5); circle (cx,cy,radius) in those units";
inline constexpr const char* kCameraConvention =
    "camera frame x right, y up, z toward the camera; orthographic, v = (0,0,1); "
    "n = ((x-cx)/r, -(y-cy)/r, sqrt(1-rho^2)); light = unit vector toward the light";
inline constexpr const char* kColorConvention =
    "per-channel linear RGB; 8-bit inputs decoded as sRGB unless told otherwise; kd and ambient "
    "per channel; ks one scalar for all channels unless model.specular_color is 'per-channel'";
// model.specular_color: how ks is shared between channels.
inline constexpr const char* kScalarSpecular = "scalar";
inline constexpr const char* kPerChannelSpecular = "per-channel";

// "incidence" or "half".
const char* FresnelAngleName(FresnelAngle angle);
// Throws std::invalid_argument unless name is "incidence" or "half".
FresnelAngle ParseFresnelAngle(const std::string& name);

}  // namespace ctfit
