#pragma once
// The reflectance models ctfit renders and fits (model.h), by name: the one
// place a model is chosen at run time. All share the slot layout of
// MaterialParameter (cook_torrance_model.h), so one parameter vector, start,
// covariance and JSON serve each; what a slot means is the model's, and a
// one-lobe model leaves the second lobe's slots unused.

#include <optional>
#include <string>
#include <utility>

#include "ctfit/brdf/cook_torrance_2_model.h"
#include "ctfit/brdf/cook_torrance_model.h"
#include "ctfit/brdf/gltf_pbr.h"
#include "ctfit/brdf/model.h"

namespace ctfit {

enum class ModelKind {
  kCookTorrance,   // the lecture's (cook_torrance_model.h), the default
  kGltfPbr,        // glTF 2.0's dielectric (gltf_pbr.h)
  kCookTorrance2,  // two Beckmann lobes, a core and a haze (cook_torrance_2_model.h)
};

// "cook-torrance", "gltf-pbr", "cook-torrance-2".
const char* ModelKindName(ModelKind kind);
// Throws std::invalid_argument naming the known models.
ModelKind ParseModelKind(const std::string& name);

// Calls f with the model's type tag (CookTorranceModel{}, GltfPbrModel{} or
// CookTorrance2Model{}), for code templated on the model.
template <typename F>
decltype(auto) VisitModel(ModelKind kind, F&& f) {
  switch (kind) {
    case ModelKind::kGltfPbr:
      return std::forward<F>(f)(GltfPbrModel{});
    case ModelKind::kCookTorrance2:
      return std::forward<F>(f)(CookTorrance2Model{});
    case ModelKind::kCookTorrance:
    default:
      return std::forward<F>(f)(CookTorranceModel{});
  }
}

// The model's own Fresnel at cosine c (exact dielectric, or glTF's Schlick).
template <typename T>
T ModelFresnel(ModelKind kind, const T& cosine, const T& eta) {
  return kind == ModelKind::kGltfPbr ? GltfPbrModel::Fresnel(cosine, eta)
                                     : CookTorranceModel::Fresnel(cosine, eta);
}

// The Fresnel cosine a model's fit uses: the one asked for (Cook-Torrance
// offers both), or v.h for glTF, whose Fresnel has no other (gltf_pbr.h).
inline FresnelAngle ModelFresnelAngle(ModelKind kind, FresnelAngle requested) {
  return kind == ModelKind::kGltfPbr ? FresnelAngle::kHalf : requested;
}

inline ParameterInfo ModelParameter(ModelKind kind, int slot) {
  return VisitModel(kind, [slot](auto model) { return decltype(model)::Parameter(slot); });
}

// Whether the model has a parameter in this slot (one-lobe models leave the
// second lobe's slots unused).
inline bool ModelUsesSlot(ModelKind kind, int slot) {
  return VisitModel(kind, [slot](auto model) { return slot < decltype(model)::kNumParameters; });
}

// Whether the model's highlight may differ per channel (--colored-specular).
inline bool ModelAllowsColoredSpecular(ModelKind kind) { return kind == ModelKind::kCookTorrance; }

}  // namespace ctfit
