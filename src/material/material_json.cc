#include "ctfit/material/material_json.h"

#include <cmath>
#include <fstream>
#include <future>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "ctfit/export/conversion.h"
#include "ctfit/material/conventions.h"
#include "ctfit/version.h"

namespace ctfit {
namespace {
using json = nlohmann::ordered_json;

json Vec(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

json ModelBlock(const Material& material) {
  return {{"name", kModelName},
          {"distribution", kDistributionName},
          {"geometry_term", kGeometryTermName},
          {"fresnel", kFresnelName},
          {"fresnel_angle", FresnelAngleName(material.fresnel_angle)},
          {"specular_color", material.colored_specular ? kPerChannelSpecular : kScalarSpecular},
          // The British spelling earlier versions wrote, kept for their readers.
          {"specular_colour", material.colored_specular ? kPerChannelSpecular : kScalarSpecular},
          {"formula", kModelFormula},
          {"conventions",
           {{"pixel", kPixelConvention},
            {"camera", kCameraConvention},
            {"color", kColorConvention},
            {"distribution_normalization", "none (no 1/pi): D(0) = 1/m^2"},
            {"specular_denominator", "n.v only (no pi, no 4)"},
            {"diffuse", "kd*max(n.l,0), no 1/pi"},
            {"light_intensity", "pixel values divided by each light's RGB intensity, so Is = 1"}}}};
}

// ks: a number, or [r, g, b] for a material with colored specular.
json Ks(const Eigen::Vector3d& ks, bool colored_specular) {
  return colored_specular ? Vec(ks) : json(ks.x());
}

json ParametersBlock(const Material& m) {
  return {{"m", m.m},
          {"eta", m.eta},
          {"ks", Ks(m.ks, m.colored_specular)},
          {"kd", Vec(m.kd)},
          {"ambient", Vec(m.ambient)}};
}

json DerivedBlock(const Material& m) {
  return {{"F0", FresnelNormalIncidence(m.eta)},
          {"note", "F0 = ((eta-1)/(eta+1))^2, the reflectance at normal incidence"}};
}

// Converted values for people who paste numbers by hand (export/conversion.h,
// docs/conventions.md "Exports"): the exact constant factors, and each target
// model's fitted parameters with the mismatch that remains.
json ExportsBlock(const Material& m) {
  json out;
  out["exact"] = {{"albedo", Vec(M_PI * m.kd)},
                  {"specular_scale", Ks(4.0 * M_PI * m.ks, m.colored_specular)},
                  {"F0", FresnelNormalIncidence(m.eta)},
                  {"ior", m.eta},
                  {"beckmann_alpha", m.m},
                  {"note",
                   "f = kd + ks F D G/((n.l)(n.v)) is rho/pi + k F D_n G/(4 (n.l)(n.v)) with "
                   "albedo rho = pi kd, "
                   "k = 4 pi ks, D_n = D/pi the normalized Beckmann distribution of alpha = m"}};
  const std::pair<const char*, TargetModel> targets[] = {
      {"gltf", TargetModel::kGltf},
      {"standard_surface", TargetModel::kStandardSurface},
      {"mitsuba_roughplastic", TargetModel::kRoughPlastic}};
  // The three conversions are independent fits (about 50 ms each): side by
  // side on their own threads.
  std::vector<std::future<TargetParameters>> converted;
  for (const auto& entry : targets) {
    converted.push_back(std::async(
        std::launch::async, [&m, target = entry.second] { return ConvertMaterial(m, target); }));
  }
  for (size_t t = 0; t < converted.size(); ++t) {
    const auto& [key, target] = targets[t];
    const TargetParameters p = converted[t].get();
    out[key] = {{"model", TargetModelName(target)},
                {"alpha", p.alpha},
                {"roughness", p.roughness},
                {"ior", p.ior},
                {"F0", p.f0},
                {"specular", p.specular},
                {"albedo", Vec(p.albedo)},
                {"mismatch", p.mismatch}};
  }
  return out;
}

bool AllFinite(const json& j) {
  if (j.is_number_float()) return std::isfinite(j.get<double>());
  if (j.is_array() || j.is_object()) {
    for (const auto& e : j)
      if (!AllFinite(e)) return false;
  }
  return true;
}

std::string Dump(const json& j) {
  if (!AllFinite(j)) throw std::runtime_error("the result contains NaN or Inf");
  return j.dump(2) + "\n";
}

// Parameter names grouped as the JSON writes them (kd and ambient as RGB).
json PerParameter(const MaterialVector& v, bool colored_specular) {
  return {{"m", v[kParamM]},
          {"eta", v[kParamEta]},
          {"ks", Ks({v[kParamKs], v[kParamKsG], v[kParamKsB]}, colored_specular)},
          {"kd", {v[kParamKdR], v[kParamKdG], v[kParamKdB]}},
          {"ambient", {v[kParamAmbientR], v[kParamAmbientG], v[kParamAmbientB]}}};
}

// The verdicts keyed like `parameters`: a string per parameter, or per
// channel [r, g, b] where the channels' verdicts differ.
json StatusBlock(const FitResult& r, bool colored) {
  auto group = [&](std::vector<int> slots) -> json {
    bool same = true;
    for (int i : slots) same = same && r.status[i] == r.status[slots[0]];
    if (same) return ParameterStatusName(r.status[slots[0]]);
    json a = json::array();
    for (int i : slots) a.push_back(ParameterStatusName(r.status[i]));
    return a;
  };
  json out = json::object();
  for (const ParameterGroup& g : ParameterGroups(colored)) out[g.name] = group(g.slots);
  return out;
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

std::string FitResultJson(const FitResult& r,
                          const std::vector<Observation>& observations,
                          const FitOptions& options) {
  json j;
  j["schema"] = kMaterialSchema;
  j["ctfit_version"] = kCtfitVersion;
  j["model"] = ModelBlock(r.material);
  j["parameters"] = ParametersBlock(r.material);
  j["derived"] = DerivedBlock(r.material);
  j["exports"] = ExportsBlock(r.material);
  json fixed = json::array();
  const bool colored = r.material.colored_specular;
  for (int i : r.fixed) fixed.push_back(MaterialParameterName(i, colored));
  j["fixed"] = fixed;
  if (r.covariance_ok) {
    j["uncertainty"] = PerParameter(r.sigma, colored);
    // In reading order, m, eta, ks (r, g, b), kd, ambient; with scalar ks
    // the tied ks_g, ks_b slots are left out (copies of ks's row).
    std::vector<int> order = {kParamM, kParamEta, kParamKs};
    if (colored) order.insert(order.end(), {kParamKsG, kParamKsB});
    for (int i = kParamKdR; i <= kParamAmbientB; ++i) order.push_back(i);
    json corr;
    corr["order"] = json::array();
    for (int i : order) corr["order"].push_back(MaterialParameterName(i, colored));
    corr["matrix"] = json::array();
    for (int i : order) {
      json row = json::array();
      for (int k : order) row.push_back(r.correlation(i, k));
      corr["matrix"].push_back(row);
    }
    j["correlation"] = corr;
  } else {
    j["uncertainty"] = nullptr;
    j["correlation"] = nullptr;
  }
  const json specular =
      colored ? json(Vec(r.specular_reflectance)) : json(r.specular_reflectance[0]);
  const json specular_sigma =
      colored ? json(Vec(r.specular_reflectance_sigma)) : json(r.specular_reflectance_sigma[0]);
  j["determined"] = {
      {"specular_reflectance",
       {{"value", specular},
        {"sigma", r.covariance_ok ? specular_sigma : json(nullptr)},
        {"fresnel_cosine", r.reference_cosine},
        {"meaning",
         "ks F(c, eta) at the highlight's peak of the first image (c = v.h, where n = h): the "
         "specular reflectance the pixels determine even where eta is not"}}}};
  json eta_decision = nullptr;
  if (r.eta_decision.tested) {
    eta_decision = {
        {"determined", r.eta_decision.determined},
        {"sigma_r",
         std::isfinite(r.eta_decision.sigma_r) ? json(r.eta_decision.sigma_r) : json(nullptr)},
        {"chi2_eta_1.2", r.eta_decision.chi2_low},
        {"chi2_eta_3", r.eta_decision.chi2_high},
        {"threshold", r.eta_decision.threshold},
        {"rule",
         "at the polished start, linearized with noise and geometry: eta is determined when "
         "chi2 of eta 1.2 or of eta 3 exceeds the threshold (r = (eta-1)/(eta+1)); else eta "
         "is held at the prior"}};
    if (!r.eta_decision.determined) eta_decision["prior"] = r.eta_prior;
  }
  j["fit"] = {
      {"status", StatusBlock(r, colored)},
      {"converged", r.converged},
      {"eta_decision", eta_decision},
      {"eta_roots", r.eta_roots},
      {"uncertainty_parts",
       {{"noise", PerParameter(r.sigma_noise, colored)},
        {"geometry", PerParameter(r.sigma_geometry, colored)},
        {"circle_sigma_px", r.circle_sigma_px},
        {"light_sigma_deg", r.light_sigma_deg_used},
        {"rule",
         "sigma^2 = noise^2 + geometry^2: pixel noise scaled by the residual variance, plus the "
         "circle's and given lights' uncertainty carried through the fit's Jacobian"}}},
      {"rmse", r.rmse},
      {"pixels", r.pixels},
      {"saturated_pixels", r.saturated_pixels},
      {"specular_fraction", r.specular_fraction},
      {"aggregation",
       {{"block", r.aggregation},
        {"blocks", r.aggregated_blocks},
        {"samples", r.samples},
        {"rule",
         "above max_full_resolution_pixels, k x k blocks of smooth shading are averaged into one "
         "sample "
         "weighted by k^2; the highlight and the terminator stay at full resolution"}}},
      {"highlight",
       {{"core_pixels", r.highlight_pixels},
        {"core_saturated", r.highlight_saturated},
        {"width_px", r.highlight_width_px},
        {"rule",
         "core: tan(angle(n, h)) < m, where D is within 1/e of its peak; width about 2 m r h_z"}}},
      {"iterations", r.iterations},
      {"circle_rounds", r.circle_rounds},
      {"termination", r.termination},
      {"initial_cost", r.initial_cost},
      {"final_cost", r.final_cost},
      {"start", PerParameter(r.start, colored)},
      {"initialization",
       options.initial ? "given"
                       : "grid scan of (m, eta), linear least squares for ks, kd, ambient"},
      {"grid_cells", r.grid_cells},
      {"rim_fraction", options.selection.rim_fraction},
      {"footprint",
       {{"mode", PixelFootprintName(options.selection.footprint)},
        {"samples_per_side", options.selection.footprint_samples},
        {"max_samples_per_side", options.selection.footprint_max_samples},
        {"pixels_integrated", r.footprint_pixels},
        {"rule",
         "area: pixels whose centre value differs from their mean by more than the tolerance at "
         "the start, and the terminator's, are predicted by k x k sub-samples, k from "
         "samples_per_side up to max_samples_per_side as their curvature needs; point: centre "
         "samples only"},
        {"tolerance", r.footprint_tolerance},
        {"tolerance_rule",
         "the selection's (2e-5 of the value), raised to a hundredth of the pixel noise over the "
         "median value, at most 1e-4, where noise hides the difference"}}},
      {"loss", {{"kind", LossKindName(options.loss.kind)}, {"scale", options.loss.scale}}},
      {"fit_light", options.fit_light},
      {"seconds", r.seconds},
      {"timing",
       {{"select", r.timing.select},
        {"scan", r.timing.scan},
        {"polish", r.timing.polish},
        {"footprints", r.timing.footprints},
        {"solve", r.timing.solve},
        {"covariance", r.timing.covariance}}}};
  j["warnings"] = r.warnings;
  json inputs = json::array();
  for (size_t k = 0; k < observations.size(); ++k) {
    const Observation& o = observations[k];
    const Eigen::Vector3d l = k < r.lights.size() ? r.lights[k] : o.light.normalized();
    json input = {
        {"path", o.label},
        {"sphere",
         {{"cx", o.sphere.cx_px}, {"cy", o.sphere.cy_px}, {"radius", o.sphere.radius_px}}},
        {"light", Vec(l)},
        {"light_source", options.fit_light ? "fitted" : o.light_source},
        {"intensity", Vec(o.intensity)},
        {"colorspace", o.image ? ColorspaceName(o.image->decoded_as) : "unknown"},
        {"format", o.image ? PixelFormatName(o.image->source_format) : "unknown"}};
    if (k < r.circles.size() && !o.sphere_covariance.isZero(0.0)) {
      const Circle& c = r.circles[k];
      input["sphere_measured"] = input["sphere"];
      input["sphere"] = {{"cx", c.cx_px}, {"cy", c.cy_px}, {"radius", c.radius_px}};
      input["sphere_source"] =
          "estimated with the material from the measured circle (detection or mask) and the pixels";
      input["sphere_sigma"] = k < r.circle_sigma.size() ? Vec(r.circle_sigma[k]) : json(nullptr);
      input["sphere_measured_sigma"] =
          Vec(o.sphere_covariance.diagonal().cwiseMax(0.0).cwiseSqrt());
    }
    if (options.fit_light) {
      json fit = {{"start", Vec(o.light.normalized())},
                  {"start_from", o.light_source},
                  {"sigma_deg", k < r.light_sigma_deg.size() ? r.light_sigma_deg[k] : 0.0}};
      if (o.given_light) {
        fit["given"] = Vec(o.given_light->normalized());
        fit["angle_to_given_deg"] = AngleBetweenDegrees(l, *o.given_light);
      }
      input["light_fit"] = fit;
    }
    inputs.push_back(input);
  }
  j["inputs"] = inputs;
  return Dump(j);
}

std::string RenderTruthJson(const Material& material,
                            const RenderOptions& o,
                            const std::string& image_path,
                            const std::string& encoding) {
  json j;
  j["schema"] = kMaterialSchema;
  j["ctfit_version"] = kCtfitVersion;
  j["model"] = ModelBlock(material);
  j["parameters"] = ParametersBlock(material);
  j["derived"] = DerivedBlock(material);
  j["render"] = {
      {"image", image_path},
      {"encoding", encoding},
      {"width", o.width},
      {"height", o.height},
      {"sphere", {{"cx", o.circle.cx_px}, {"cy", o.circle.cy_px}, {"radius", o.circle.radius_px}}},
      {"light", Vec(o.light.normalized())},
      {"light_intensity", Vec(o.light_intensity)},
      {"background", Vec(o.background)},
      {"backdrop", BackdropName(o.backdrop)},
      {"supersamples", o.supersamples},
      {"edge_supersamples", o.edge_supersamples},
      {"noise_sigma", o.noise_sigma},
      {"seed", o.seed}};
  return Dump(j);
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
  m.m = Number(p, "m", label);
  m.eta = Number(p, "eta", label);
  m.ks = Rgb(p, "ks", label);
  m.colored_specular = p["ks"].is_array();  // Rgb above required the key
  m.kd = Rgb(p, "kd", label);
  m.ambient = p.contains("ambient") ? Rgb(p, "ambient", label) : Eigen::Vector3d::Zero();
  m.fresnel_angle = FresnelAngle::kIncidence;
  if (j.contains("model") && j["model"].is_object() && j["model"].contains("fresnel_angle")) {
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
