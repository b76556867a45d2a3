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
constexpr EnumName<ModelKind> kModelKinds[] = {
    {ModelKind::kCookTorrance, CookTorranceModel::kName},
    {ModelKind::kGltfPbr, GltfPbrModel::kName},
    {ModelKind::kCookTorrance2, CookTorrance2Model::kName}};
}  // namespace

const char* ModelKindName(ModelKind kind) { return NameOf(kind, kModelKinds); }

ModelKind ParseModelKind(const std::string& name) {
  if (const std::optional<ModelKind> k = ValueOf(name, kModelKinds)) return *k;
  throw std::invalid_argument("unknown model '" + name +
                              "' (cook-torrance, cook-torrance-2, gltf-pbr)");
}

// The name of the scalar specular weight's slot: "ks", glTF's "light_scale",
// or the core lobe's "ks1".
static const char* ScalarSpecularName(ModelKind model) {
  switch (model) {
    case ModelKind::kGltfPbr:
      return "light_scale";
    case ModelKind::kCookTorrance2:
      return "ks1";
    default:
      return "ks";
  }
}

const char* MaterialParameterName(int index, bool colored_specular, ModelKind model) {
  if (index < 0 || index >= kNumMaterialParameters) return "?";
  if (index == kParamKs && !colored_specular) return ScalarSpecularName(model);
  return ModelParameter(model, index).name;
}

std::vector<ParameterGroup> ParameterGroups(bool colored_specular, ModelKind model) {
  const bool gltf = model == ModelKind::kGltfPbr;
  std::vector<ParameterGroup> groups = {
      {ModelParameter(model, kParamM).name, {kParamM}},
      {gltf ? "ior" : "eta", {kParamEta}},
      {ScalarSpecularName(model),
       colored_specular ? std::vector<int>{kParamKs, kParamKsG, kParamKsB}
                        : std::vector<int>{kParamKs}},
      {gltf ? "diffuse" : "kd", {kParamKdR, kParamKdG, kParamKdB}},
      {"ambient", {kParamAmbientR, kParamAmbientG, kParamAmbientB}}};
  if (ModelUsesSlot(model, kParamM2)) {
    groups.push_back({ModelParameter(model, kParamM2).name, {kParamM2}});
    groups.push_back({ModelParameter(model, kParamKs2).name, {kParamKs2}});
  }
  return groups;
}

std::optional<int> MaterialParameterFromName(const std::string& name, ModelKind model) {
  if (name == ScalarSpecularName(model)) return int(kParamKs);
  for (int i = 0; i < kNumMaterialParameters; ++i) {
    if (ModelUsesSlot(model, i) && name == ModelParameter(model, i).name) return i;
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
          ks.z(),
          m2,
          ks2};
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
  mat.m2 = p[kParamM2];
  mat.ks2 = p[kParamKs2];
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
  if (model == ModelKind::kCookTorrance2) return ks.x() + ks2;
  return colored_specular ? Rec709Luminance(ks.x(), ks.y(), ks.z()) : ks.x();
}

void Material::Check() const {
  const MaterialVector p = ToVector();
  if (!colored_specular && !(ks.x() == ks.y() && ks.x() == ks.z())) {
    throw std::invalid_argument(
        "ks differs between channels but the material is not colored_specular");
  }
  if (colored_specular && !ModelAllowsColoredSpecular(model)) {
    throw std::invalid_argument(std::string("the ") + ModelKindName(model) +
                                " model's highlight is white: no per-channel specular "
                                "(fit a colored highlight with cook-torrance --colored-specular)");
  }
  for (int i = 0; i < kNumMaterialParameters; ++i) {
    if (!ModelUsesSlot(model, i)) continue;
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

ShadingTerms MaterialTerms(const Material& material, const ShadingCosines<double>& c) {
  return MaterialTerms(material, material.ToVector(), c);
}

ShadingTerms MaterialTerms(const Material& material,
                           const MaterialVector& p,
                           const ShadingCosines<double>& c) {
  return VisitModel(material.model, [&](auto model) {
    using Model = decltype(model);
    const std::array<double, Model::kNumBasis> basis =
        Model::Basis(c, p.data(), material.fresnel_angle);
    ShadingTerms out;
    out.diffuse = basis[Model::kDiffuseTerm];
    for (int k = 0; k < Model::kNumBasis; ++k) {
      if (!Model::IsSpecularTerm(k)) continue;
      for (int ch = 0; ch < 3; ++ch)
        out.specular[ch] += p[Model::BasisSlot(k, ch, true)] * basis[k];
    }
    return out;
  });
}

Eigen::Vector3d ShadeMaterial(const Material& material,
                              const Eigen::Vector3d& n,
                              const Eigen::Vector3d& l,
                              const Eigen::Vector3d& light_intensity) {
  const ShadingCosines<double> c = ComputeShadingCosines<double>(n, l, kViewDirection);
  const MaterialVector p = material.ToVector();
  return VisitModel(material.model, [&](auto model) {
    using Model = decltype(model);
    const std::array<double, Model::kNumBasis> basis =
        Model::Basis(c, p.data(), material.fresnel_angle);
    // The light's intensity scales the specular terms: ks Is S.
    Eigen::Vector3d out;
    for (int ch = 0; ch < 3; ++ch) {
      std::array<double, Model::kNumBasis> lit = basis;
      for (int k = 0; k < Model::kNumBasis; ++k)
        if (Model::IsSpecularTerm(k)) lit[k] *= light_intensity[ch];
      out[ch] = ModelChannel<Model>(lit, p.data(), ch, true);
    }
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
