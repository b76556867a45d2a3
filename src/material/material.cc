// A material of one of ctfit's models: names, domains, its vector of model slots, and
// its shading with doubles (material.h).
#include "ctfit/material/material.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "ctfit/geometry/sphere.h"
#include "ctfit/image/color.h"
#include "ctfit/material/conventions.h"
#include "ctfit/util/enum_names.h"

namespace ctfit {
namespace {
constexpr EnumName<ModelKind> kModelKinds[] = {{ModelKind::kCookTorrance, CookTorranceModel::kName},
                                               {ModelKind::kGltfPbr, GltfPbrModel::kName}};
}  // namespace

const char* ModelKindName(ModelKind kind) { return NameOf(kind, kModelKinds); }

ModelKind ParseModelKind(const std::string& name) {
  if (const std::optional<ModelKind> k = ValueOf(name, kModelKinds)) return *k;
  throw std::invalid_argument("unknown model '" + name + "' (cook-torrance, gltf-pbr)");
}

// The name of the scalar specular weight's slot: "ks", or glTF's "light_scale".
static const char* ScalarSpecularName(ModelKind model) {
  return model == ModelKind::kGltfPbr ? "light_scale" : "ks";
}

const char* MaterialParameterName(int index, bool colored_specular, ModelKind model) {
  if (index < 0 || index >= kNumMaterialParameters) return "?";
  if (index == kParamKs && !colored_specular) return ScalarSpecularName(model);
  return ModelParameter(model, index).name;
}

std::vector<ParameterGroup> ParameterGroups(bool colored_specular, ModelKind model) {
  const bool gltf = model == ModelKind::kGltfPbr;
  return {{gltf ? "roughness" : "m", {kParamM}},
          {gltf ? "ior" : "eta", {kParamEta}},
          {ScalarSpecularName(model),
           colored_specular ? std::vector<int>{kParamKs, kParamKsG, kParamKsB}
                            : std::vector<int>{kParamKs}},
          {gltf ? "diffuse" : "kd", {kParamKdR, kParamKdG, kParamKdB}},
          {"ambient", {kParamAmbientR, kParamAmbientG, kParamAmbientB}}};
}

std::optional<int> MaterialParameterFromName(const std::string& name, ModelKind model) {
  if (name == ScalarSpecularName(model)) return int(kParamKs);
  for (int i = 0; i < kNumMaterialParameters; ++i) {
    if (name == ModelParameter(model, i).name) return i;
  }
  return std::nullopt;
}

double MaterialLowerBound(int index, ModelKind model) { return ModelParameter(model, index).lower; }

double MaterialUpperBound(int index, ModelKind model) { return ModelParameter(model, index).upper; }

MaterialVector Material::ToVector() const {
  return {m,
          eta,
          ks.x(),
          kd.x(),
          kd.y(),
          kd.z(),
          ambient.x(),
          ambient.y(),
          ambient.z(),
          ks.y(),
          ks.z()};
}

Material Material::FromVector(const MaterialVector& p,
                              FresnelAngle angle,
                              bool colored_specular,
                              ModelKind model) {
  Material mat;
  mat.model = model;
  mat.m = p[kParamM];
  mat.eta = p[kParamEta];
  mat.colored_specular = colored_specular;
  mat.ks = colored_specular ? Eigen::Vector3d(p[kParamKs], p[kParamKsG], p[kParamKsB])
                            : Eigen::Vector3d::Constant(p[kParamKs]);
  mat.kd = {p[kParamKdR], p[kParamKdG], p[kParamKdB]};
  mat.ambient = {p[kParamAmbientR], p[kParamAmbientG], p[kParamAmbientB]};
  mat.fresnel_angle = angle;
  return mat;
}

Material Material::Plastic(
    double m, double eta, double ks, const Eigen::Vector3d& kd, const Eigen::Vector3d& ambient) {
  Material out;
  out.m = m;
  out.eta = eta;
  out.SetScalarKs(ks);
  out.kd = kd;
  out.ambient = ambient;
  return out;
}

double Material::ks_luminance() const {
  // Exactly ks for scalar ks (the weights' sum rounds to 1 - 1e-16).
  return colored_specular ? Rec709Luminance(ks.x(), ks.y(), ks.z()) : ks.x();
}

void Material::Check() const {
  const MaterialVector p = ToVector();
  if (!colored_specular && !(ks.x() == ks.y() && ks.x() == ks.z())) {
    throw std::invalid_argument(
        "ks differs between channels but the material is not colored_specular");
  }
  if (model == ModelKind::kGltfPbr && colored_specular) {
    throw std::invalid_argument(
        "the gltf-pbr model's dielectric highlight is white: no per-channel specular "
        "(fit a colored highlight with cook-torrance --colored-specular)");
  }
  for (int i = 0; i < kNumMaterialParameters; ++i) {
    const double lower = MaterialLowerBound(i, model), upper = MaterialUpperBound(i, model);
    if (!std::isfinite(p[i]) || p[i] < lower || p[i] > upper) {
      std::ostringstream s;
      s << MaterialParameterName(i, colored_specular, model) << " = " << p[i] << " is outside ["
        << lower << ", " << upper << "]";
      throw std::invalid_argument(s.str());
    }
  }
}

std::string FormatKs(const Material& m, int digits) {
  char text[128];
  if (m.colored_specular) {
    std::snprintf(text,
                  sizeof(text),
                  "(%.*g,%.*g,%.*g)",
                  digits,
                  m.ks.x(),
                  digits,
                  m.ks.y(),
                  digits,
                  m.ks.z());
  } else {
    std::snprintf(text, sizeof(text), "%.*g", digits, m.ks.x());
  }
  return text;
}

std::array<double, 2> MaterialBasis(const Material& material, const ShadingCosines<double>& c) {
  const MaterialVector p = material.ToVector();
  return VisitModel(material.model, [&](auto model) -> std::array<double, 2> {
    using Model = decltype(model);
    static_assert(Model::kNumBasis == 2 && Model::kDiffuseTerm == 0 && Model::kSpecularTerm == 1);
    return Model::Basis(c, p.data(), material.fresnel_angle);
  });
}

Eigen::Vector3d ShadeMaterial(const Material& material,
                              const Eigen::Vector3d& n,
                              const Eigen::Vector3d& l,
                              const Eigen::Vector3d& light_intensity) {
  const ShadingCosines<double> c = ComputeShadingCosines<double>(n, l, kViewDirection);
  const MaterialVector p = material.ToVector();
  // The light's intensity scales the specular term: ks Is S.
  MaterialVector lit = p;
  for (int ch = 0; ch < 3; ++ch) lit[KsParameter(ch)] = material.ks[ch] * light_intensity[ch];
  return VisitModel(material.model, [&](auto model) {
    using Model = decltype(model);
    const std::array<double, Model::kNumBasis> basis =
        Model::Basis(c, p.data(), material.fresnel_angle);
    Eigen::Vector3d out;
    for (int ch = 0; ch < 3; ++ch) out[ch] = ModelChannel<Model>(basis, lit.data(), ch, true);
    return out;
  });
}

namespace {
constexpr EnumName<FresnelAngle> kFresnelAngles[] = {{FresnelAngle::kIncidence, "incidence"},
                                                     {FresnelAngle::kHalf, "half"}};
}  // namespace

const char* FresnelAngleName(FresnelAngle angle) { return NameOf(angle, kFresnelAngles); }

FresnelAngle ParseFresnelAngle(const std::string& name) {
  if (const std::optional<FresnelAngle> a = ValueOf(name, kFresnelAngles)) return *a;
  throw std::invalid_argument("fresnel angle '" + name + "' is not 'incidence' or 'half'");
}

}  // namespace ctfit
