// A material to the blocks of its JSON document, and a JSON document back to
// a material, with a message naming the file and key for anything wrong.
#include "ctfit/material/material_json.h"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "ctfit/material/conventions.h"
#include "ctfit/material/material_json_blocks.h"
#include "ctfit/version.h"

namespace ctfit {
namespace {
using json = nlohmann::ordered_json;

// model.conventions.distribution_normalization.
constexpr const char* kDistributionNormalization = "none (no 1/pi): D(0) = 1/m^2";

json Conventions() {
  return {{"pixel", kPixelConvention},
          {"camera", kCameraConvention},
          {"color", kColorConvention},
          // An alias, for readers that look for the key in British spelling.
          {"colour", kColorConvention}};
}

json CookTorranceModelBlock(const Material& material) {
  json conventions = Conventions();
  conventions["distribution_normalization"] = kDistributionNormalization;
  // The alias in the spelling earlier versions wrote, for their readers.
  conventions["distribution_normalisation"] = kDistributionNormalization;
  conventions["specular_denominator"] = "n.v only (no pi, no 4)";
  conventions["diffuse"] = "kd*max(n.l,0), no 1/pi";
  conventions["light_intensity"] = "pixel values divided by each light's RGB intensity, so Is = 1";
  const bool two_lobes = material.model == ModelKind::kCookTorrance2;
  return {{"name", ModelKindName(material.model)},
          {"distribution", two_lobes ? kTwoLobeDistributionName : kDistributionName},
          {"geometry_term", kGeometryTermName},
          {"fresnel", kFresnelName},
          {"fresnel_angle", FresnelAngleName(material.fresnel_angle)},
          {"specular_color", material.colored_specular ? kPerChannelSpecular : kScalarSpecular},
          // An alias, for readers that look for the key in British spelling.
          {"specular_colour", material.colored_specular ? kPerChannelSpecular : kScalarSpecular},
          {"formula", two_lobes ? kTwoLobeModelFormula : kModelFormula},
          {"conventions", conventions}};
}

json GltfModelBlock() {
  json conventions = Conventions();
  conventions["distribution_normalization"] = "normalized, D(n) = 1/(pi alpha^2)";
  conventions["diffuse"] = "diffuse = E*baseColor/pi: the weight of (1-F)*max(n.l,0)";
  conventions["light_intensity"] =
      "pixel values divided by each light's RGB intensity; light_scale E is what remains";
  return {{"name", GltfPbrModel::kName},
          {"distribution", kGltfDistributionName},
          {"geometry_term", kGltfGeometryTermName},
          {"fresnel", kGltfFresnelName},
          {"fresnel_angle", "half"},
          {"specular_color", kScalarSpecular},
          {"formula", kGltfModelFormula},
          {"fixed", {{"metallic", 0.0}, {"specularFactor", 1.0}, {"specularColorFactor", 1.0}}},
          {"conventions", conventions}};
}

json ModelBlock(const Material& material) {
  return material.model == ModelKind::kGltfPbr ? GltfModelBlock()
                                               : CookTorranceModelBlock(material);
}

json ParametersBlock(const Material& m) {
  if (m.model == ModelKind::kGltfPbr) {
    return {{"roughness", m.m},
            {"ior", m.eta},
            {"light_scale", m.ks.x()},
            {"diffuse", JsonVector(m.kd)},
            {"ambient", JsonVector(m.ambient)}};
  }
  if (m.model == ModelKind::kCookTorrance2) {
    return {{"m1", m.m},
            {"m2", m.m2},
            {"eta", m.eta},
            {"ks1", m.ks.x()},
            {"ks2", m.ks2},
            {"kd", JsonVector(m.kd)},
            {"ambient", JsonVector(m.ambient)}};
  }
  return {{"m", m.m},
          {"eta", m.eta},
          {"ks", KsJson(m.ks, m.colored_specular)},
          {"kd", JsonVector(m.kd)},
          {"ambient", JsonVector(m.ambient)}};
}

json DerivedBlock(const Material& m) {
  json derived = {{"F0", FresnelNormalIncidence(m.eta)}};
  if (m.model == ModelKind::kGltfPbr) {
    const MaterialVector p = m.ToVector();
    const GltfPbrInputs in = GltfInputsOfSlots(p.data());
    // Ready to paste: the glTF material of the fit (under a light of
    // irradiance light_scale).
    derived["gltf"] = {{"baseColorFactor", JsonVector(in.base_color)},
                       {"metallicFactor", in.metallic},
                       {"roughnessFactor", in.roughness},
                       {"ior", in.ior},
                       {"specularFactor", in.specular},
                       {"specularColorFactor", JsonVector(in.specular_color)}};
    derived["note"] =
        "F0 = ((ior-1)/(ior+1))^2; baseColorFactor = pi*diffuse/light_scale (pi*diffuse when "
        "light_scale is 0, which leaves it undetermined)";
    return derived;
  }
  if (m.model == ModelKind::kCookTorrance2) {
    // Cook and Torrance's own parameters of the mixture.
    const double ks = m.ks.x() + m.ks2;
    derived["ks"] = ks;
    derived["w1"] = ks > 0 ? m.ks.x() / ks : 1.0;
    derived["w2"] = ks > 0 ? m.ks2 / ks : 0.0;
    derived["note"] =
        "F0 = ((eta-1)/(eta+1))^2; ks = ks1 + ks2, w1 = ks1/ks, w2 = ks2/ks (w1 = 1 when ks is "
        "0, which leaves them undetermined)";
    return derived;
  }
  derived["note"] = "F0 = ((eta-1)/(eta+1))^2, the reflectance at normal incidence";
  return derived;
}

// The first key path ("exports.gltf.mismatch", "x[2]") holding NaN or Inf,
// or nothing if every number is finite.
std::optional<std::string> NonFinite(const json& j, const std::string& path) {
  if (j.is_number_float()) {
    if (std::isfinite(j.get<double>())) return std::nullopt;
    return path;
  }
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it) {
      if (auto bad = NonFinite(it.value(), path.empty() ? it.key() : path + "." + it.key()))
        return bad;
    }
  } else if (j.is_array()) {
    for (size_t i = 0; i < j.size(); ++i) {
      if (auto bad = NonFinite(j[i], path + "[" + std::to_string(i) + "]")) return bad;
    }
  }
  return std::nullopt;
}

double Number(const json& j, const std::string& key, const std::string& label) {
  if (!j.contains(key)) throw std::runtime_error(label + ": missing key parameters." + key);
  const json& v = j.at(key);
  if (!v.is_number()) throw std::runtime_error(label + ": parameters." + key + " is not a number");
  return v.get<double>();
}

Eigen::Vector3d Rgb(const json& j, const std::string& key, const std::string& label) {
  if (!j.contains(key)) throw std::runtime_error(label + ": missing key parameters." + key);
  const json& v = j.at(key);
  if (v.is_number()) return Eigen::Vector3d::Constant(v.get<double>());
  if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() ||
      !v[2].is_number()) {
    throw std::runtime_error(label + ": parameters." + key + " is not a number or [r, g, b]");
  }
  return {v[0].get<double>(), v[1].get<double>(), v[2].get<double>()};
}

}  // namespace

json JsonVector(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

json KsJson(const Eigen::Vector3d& ks, bool colored_specular) {
  return colored_specular ? JsonVector(ks) : json(ks.x());
}

json ParameterValuesJson(const MaterialVector& values, bool colored_specular, ModelKind model) {
  json out;
  for (const ParameterGroup& g : ParameterGroups(colored_specular, model)) {
    if (g.slots.size() == 1) {
      out[g.name] = values[size_t(g.slots[0])];
    } else {
      json channels = json::array();
      for (int slot : g.slots) channels.push_back(values[size_t(slot)]);
      out[g.name] = channels;
    }
  }
  return out;
}

json MaterialDocument(const Material& material) {
  json j;
  j["schema"] = kMaterialSchema;
  j["ctfit_version"] = kCtfitVersion;
  j["model"] = ModelBlock(material);
  j["parameters"] = ParametersBlock(material);
  j["derived"] = DerivedBlock(material);
  return j;
}

std::string DumpFiniteJson(const json& document) {
  if (const auto bad = NonFinite(document, ""))
    throw std::runtime_error("the result contains NaN or Inf (at " + *bad + ")");
  return document.dump(2) + "\n";
}

Material ParseMaterialJson(const std::string& text, const std::string& label) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    throw std::runtime_error(label + ": not valid JSON (" + std::string(e.what()) + ")");
  }
  if (!j.is_object()) throw std::runtime_error(label + ": not a JSON object");
  if (j.contains("schema") && j["schema"] != kMaterialSchema) {
    throw std::runtime_error(label + ": schema is not " + std::string(kMaterialSchema));
  }
  if (!j.contains("parameters") || !j["parameters"].is_object()) {
    throw std::runtime_error(label + ": missing object 'parameters'");
  }
  const json& p = j["parameters"];
  Material m;
  if (j.contains("model") && j["model"].is_object() && j["model"].contains("name")) {
    const json& name = j["model"]["name"];
    if (!name.is_string()) throw std::runtime_error(label + ": model.name is not a string");
    try {
      m.model = ParseModelKind(name.get<std::string>());
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(label + ": model.name: " + e.what());
    }
  }
  if (m.model == ModelKind::kGltfPbr) {
    m.m = Number(p, "roughness", label);
    m.eta = Number(p, "ior", label);
    m.SetScalarKs(Number(p, "light_scale", label));
    m.kd = Rgb(p, "diffuse", label);
    m.fresnel_angle = FresnelAngle::kHalf;
  } else if (m.model == ModelKind::kCookTorrance2) {
    m.m = Number(p, "m1", label);
    m.m2 = Number(p, "m2", label);
    m.eta = Number(p, "eta", label);
    m.SetScalarKs(Number(p, "ks1", label));
    m.ks2 = Number(p, "ks2", label);
    m.kd = Rgb(p, "kd", label);
    m.fresnel_angle = FresnelAngle::kIncidence;
  } else {
    m.m = Number(p, "m", label);
    m.eta = Number(p, "eta", label);
    m.ks = Rgb(p, "ks", label);
    m.colored_specular = p["ks"].is_array();  // Rgb above required the key
    m.kd = Rgb(p, "kd", label);
    m.fresnel_angle = FresnelAngle::kIncidence;
  }
  m.ambient = p.contains("ambient") ? Rgb(p, "ambient", label) : Eigen::Vector3d::Zero();
  if (m.model != ModelKind::kGltfPbr && j.contains("model") && j["model"].is_object() &&
      j["model"].contains("fresnel_angle")) {
    const json& a = j["model"]["fresnel_angle"];
    if (!a.is_string()) throw std::runtime_error(label + ": model.fresnel_angle is not a string");
    try {
      m.fresnel_angle = ParseFresnelAngle(a.get<std::string>());
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(label + ": " + e.what());
    }
  }
  try {
    m.Check();
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(label + ": " + e.what());
  }
  return m;
}

Material ReadMaterialJson(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::ostringstream s;
  s << in.rdbuf();
  if (in.bad()) throw std::runtime_error(path + ": cannot read");
  return ParseMaterialJson(s.str(), path);
}

}  // namespace ctfit
