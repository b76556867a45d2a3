#include "ctfit/material/material.h"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "ctfit/geometry/sphere.h"
#include "ctfit/material/conventions.h"

namespace ctfit {
namespace {
constexpr const char* kNames[kNumMaterialParameters] = {
    "m", "eta", "ks", "kd_r", "kd_g", "kd_b", "ambient_r", "ambient_g", "ambient_b"};
}

const char* MaterialParameterName(int index) {
  if (index < 0 || index >= kNumMaterialParameters) return "?";
  return kNames[index];
}

std::optional<int> MaterialParameterFromName(const std::string& name) {
  for (int i = 0; i < kNumMaterialParameters; ++i) {
    if (name == kNames[i]) return i;
  }
  return std::nullopt;
}

double MaterialLowerBound(int index) {
  switch (index) {
    case kParamM: return kMinRoughness;
    case kParamEta: return kMinEta;
    default: return 0.0;
  }
}

double MaterialUpperBound(int index) {
  switch (index) {
    case kParamM: return kMaxRoughness;
    case kParamEta: return kMaxEta;
    default: return std::numeric_limits<double>::infinity();
  }
}

MaterialVector Material::ToVector() const {
  return {m, eta, ks, kd.x(), kd.y(), kd.z(), ambient.x(), ambient.y(), ambient.z()};
}

Material Material::FromVector(const MaterialVector& p, FresnelAngle angle) {
  Material mat;
  mat.m = p[kParamM];
  mat.eta = p[kParamEta];
  mat.ks = p[kParamKs];
  mat.kd = {p[kParamKdR], p[kParamKdG], p[kParamKdB]};
  mat.ambient = {p[kParamAmbientR], p[kParamAmbientG], p[kParamAmbientB]};
  mat.fresnel_angle = angle;
  return mat;
}

void Material::Check() const {
  const MaterialVector p = ToVector();
  for (int i = 0; i < kNumMaterialParameters; ++i) {
    if (!std::isfinite(p[i]) || p[i] < MaterialLowerBound(i) || p[i] > MaterialUpperBound(i)) {
      std::ostringstream s;
      s << MaterialParameterName(i) << " = " << p[i] << " is outside [" << MaterialLowerBound(i)
        << ", " << MaterialUpperBound(i) << "]";
      throw std::invalid_argument(s.str());
    }
  }
}

Eigen::Vector3d ShadeMaterial(const Material& material,
                              const Eigen::Vector3d& n,
                              const Eigen::Vector3d& l,
                              const Eigen::Vector3d& light_intensity) {
  const ShadingCosines<double> c = ComputeShadingCosines<double>(n, l, kViewDirection);
  const double s = CookTorranceS(c, material.m, material.eta, material.fresnel_angle);
  const double diffuse = DiffuseCosine(c);
  Eigen::Vector3d out;
  for (int ch = 0; ch < 3; ++ch) {
    out[ch] = CookTorranceChannel(
        diffuse, s, material.ks, material.kd[ch], material.ambient[ch], light_intensity[ch]);
  }
  return out;
}

const char* FresnelAngleName(FresnelAngle angle) {
  return angle == FresnelAngle::kIncidence ? "incidence" : "half";
}

FresnelAngle ParseFresnelAngle(const std::string& name) {
  if (name == "incidence") return FresnelAngle::kIncidence;
  if (name == "half") return FresnelAngle::kHalf;
  throw std::invalid_argument("fresnel angle '" + name + "' is not 'incidence' or 'half'");
}

}  // namespace ctfit
