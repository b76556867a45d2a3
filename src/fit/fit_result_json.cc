// The fit-result JSON: the material document with the fit's uncertainty,
// verdicts, diagnostics and inputs, key by key as docs/material-json.md
// documents them.
#include "ctfit/fit/fit_result_json.h"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <tuple>

#include "ctfit/material/conventions.h"
#include "ctfit/material/material_json_blocks.h"

namespace ctfit {
namespace {
using json = nlohmann::ordered_json;

// Converted values for people who paste numbers by hand (export/conversion.h,
// docs/conventions.md "Exports"): the exact constant factors, and each target
// model's fitted parameters with the mismatch that remains.
json ExportsBlock(const Material& m, const ExportConversions& exports) {
  json out;
  if (m.model == ModelKind::kGltfPbr) {
    const MaterialVector v = m.ToVector();
    const GltfPbrInputs in = GltfInputsOfSlots(v.data());
    out["exact"] = {{"baseColorFactor", JsonVector(in.base_color)},
                    {"roughnessFactor", in.roughness},
                    {"ior", in.ior},
                    {"light_scale", m.ks.x()},
                    {"note", "the fitted model is glTF's own: its glTF export is exact"}};
  } else {
    out["exact"] = {{"albedo", JsonVector(M_PI * m.kd)},
                    {"specular_scale", KsJson(4.0 * M_PI * m.ks, m.colored_specular)},
                    {"F0", FresnelNormalIncidence(m.eta)},
                    {"ior", m.eta},
                    {"beckmann_alpha", m.m},
                    {"note",
                     "f = kd + ks F D G/((n.l)(n.v)) is rho/pi + k F D_n G/(4 (n.l)(n.v)) with "
                     "albedo rho = pi kd, "
                     "k = 4 pi ks, D_n = D/pi the normalized Beckmann distribution of alpha = m"}};
  }
  const std::tuple<const char*, TargetModel, const TargetParameters&> targets[] = {
      {"gltf", TargetModel::kGltf, exports.gltf},
      {"standard_surface", TargetModel::kStandardSurface, exports.standard_surface},
      {"mitsuba_roughplastic", TargetModel::kRoughPlastic, exports.rough_plastic},
      {"blender_principled", TargetModel::kBlenderPrincipled, exports.blender}};
  for (const auto& [key, target, p] : targets) {
    out[key] = {{"model", TargetModelName(target)},
                {"alpha", p.alpha},
                {"roughness", p.roughness},
                {"ior", p.ior},
                {"F0", p.f0},
                {"specular", p.specular},
                {"albedo", JsonVector(p.albedo)},
                {"scale", p.scale},
                {"mismatch", p.mismatch},
                {"mismatch_lights", p.mismatch_lights},
                {"exact_factors_mismatch", p.exact_mismatch},
                {"note",
                 "albedo and specular divided by scale (one for all channels); mismatch: "
                 "relative RMS of the sphere's pictures under the fit's lights"}};
  }
  return out;
}

// How --model auto chose (model_choice.h).
json ModelChoiceJson(const ModelChoice& c) {
  json scores = json::array();
  for (const ModelScore& s : c.scores) {
    json row = {{"model", ModelKindName(s.model)}, {"usable", s.usable}};
    if (!s.usable) {
      row["failure"] = s.failure;
    } else {
      row["train_relative_rmse"] = s.train_relative_rmse;
      row["free_parameters"] = s.free_parameters;
      if (c.cross_validated) {
        row["held_out_relative_rmse"] = s.held_out_relative_rmse;
      } else {
        row["bic"] = s.bic;
      }
    }
    scores.push_back(row);
  }
  return {{"chosen", ModelKindName(c.chosen)},
          {"method",
           c.cross_validated ? "cross-validation: fit the odd-numbered images, predict the even"
                             : "BIC = n ln(RSS/n) + k ln(n) over every image"},
          {"reason", c.reason},
          {"scores", scores}};
}

json Correlation(const FitResult& r, bool colored) {
  // In reading order, m, eta, ks (r, g, b), kd, ambient (then m2, ks2 for
  // cook-torrance-2); with scalar ks the tied ks_g, ks_b slots are left out
  // (copies of ks's row).
  std::vector<int> order = {kParamM, kParamEta, kParamKs};
  if (colored) order.insert(order.end(), {kParamKsG, kParamKsB});
  for (int i = kParamKdR; i <= kParamAmbientB; ++i) order.push_back(i);
  if (ModelUsesSlot(r.material.model, kParamM2)) order.insert(order.end(), {kParamM2, kParamKs2});
  json corr;
  corr["order"] = json::array();
  for (int i : order) corr["order"].push_back(MaterialParameterName(i, colored, r.material.model));
  corr["matrix"] = json::array();
  for (int i : order) {
    json row = json::array();
    for (int k : order) row.push_back(r.correlation(i, k));
    corr["matrix"].push_back(row);
  }
  return corr;
}

// cook-torrance-2's ks = ks1 + ks2 and haze weight w2 = ks2 / ks, with sigmas
// from the fitted weights' covariance (first order).
json Mixture(const FitResult& r) {
  const double ks1 = r.material.ks.x(), ks2 = r.material.ks2, ks = ks1 + ks2;
  const auto cov = [&](int i, int j) { return r.correlation(i, j) * r.sigma[i] * r.sigma[j]; };
  const double var_ks =
      cov(kParamKs, kParamKs) + cov(kParamKs2, kParamKs2) + 2 * cov(kParamKs, kParamKs2);
  // dw2/dks1 = -ks2/ks^2, dw2/dks2 = ks1/ks^2.
  const double a = ks > 0 ? -ks2 / (ks * ks) : 0.0, b = ks > 0 ? ks1 / (ks * ks) : 0.0;
  const double var_w2 = a * a * cov(kParamKs, kParamKs) + b * b * cov(kParamKs2, kParamKs2) +
                        2 * a * b * cov(kParamKs, kParamKs2);
  const auto sigma = [&](double var) {
    return r.covariance_ok && var >= 0 ? json(std::sqrt(var)) : json(nullptr);
  };
  return {{"ks", {{"value", ks}, {"sigma", sigma(var_ks)}}},
          {"w2", {{"value", ks > 0 ? ks2 / ks : 0.0}, {"sigma", sigma(var_w2)}}},
          {"meaning",
           "Cook and Torrance's ks = ks1 + ks2 and the haze lobe's weight w2 = ks2/ks (w1 = 1 - "
           "w2), from the fitted ks1, ks2 and their covariance"}};
}

json Determined(const FitResult& r, bool colored) {
  const json specular =
      colored ? JsonVector(r.specular_reflectance) : json(r.specular_reflectance[0]);
  const json specular_sigma =
      colored ? JsonVector(r.specular_reflectance_sigma) : json(r.specular_reflectance_sigma[0]);
  json out = {{"specular_reflectance",
               {{"value", specular},
                {"sigma", r.covariance_ok ? specular_sigma : json(nullptr)},
                {"fresnel_cosine", r.reference_cosine},
                {"meaning",
                 "ks F(c, eta) at the highlight's peak of the first image (c = v.h, where n = h): "
                 "the specular reflectance the pixels determine even where eta is not"}}}};
  if (r.material.model == ModelKind::kCookTorrance2) out["mixture"] = Mixture(r);
  return out;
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
  for (const ParameterGroup& g : ParameterGroups(colored, r.material.model))
    out[g.name] = group(g.slots);
  return out;
}

json EtaDecision(const FitResult& r) {
  if (!r.eta_decision.tested) return nullptr;
  json out = {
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
  if (!r.eta_decision.determined) out["prior"] = r.eta_prior;
  return out;
}

// What the blocks below record, in words (their "rule" keys).
constexpr const char* kUncertaintyRule =
    "sigma^2 = noise^2 + geometry^2: pixel noise scaled by the residual variance, plus the "
    "circle's and given lights' uncertainty carried through the fit's Jacobian";
constexpr const char* kAggregationRule =
    "above max_full_resolution_pixels, k x k blocks of smooth shading are averaged into one "
    "sample weighted by k^2; the highlight and the terminator stay at full resolution";
constexpr const char* kHighlightRule =
    "core: tan(angle(n, h)) < m, where D is within 1/e of its peak; width about 2 m r h_z";

json UncertaintyParts(const FitResult& r, bool colored) {
  return {{"noise", ParameterValuesJson(r.sigma_noise, colored, r.material.model)},
          {"geometry", ParameterValuesJson(r.sigma_geometry, colored, r.material.model)},
          {"circle_sigma_px", r.circle_sigma_px},
          {"light_sigma_deg", r.light_sigma_deg_used},
          {"rule", kUncertaintyRule}};
}

json Aggregation(const FitResult& r) {
  return {{"block", r.aggregation},
          {"blocks", r.aggregated_blocks},
          {"samples", r.samples},
          {"rule", kAggregationRule}};
}

json Highlight(const FitResult& r) {
  return {{"core_pixels", r.highlight_pixels},
          {"core_saturated", r.highlight_saturated},
          {"width_px", r.highlight_width_px},
          {"rule", kHighlightRule}};
}

json Footprint(const FitResult& r, const PixelSelection& selection) {
  return {{"mode", PixelFootprintName(selection.footprint)},
          {"samples_per_side", selection.footprint_samples},
          {"max_samples_per_side", selection.footprint_max_samples},
          {"pixels_integrated", r.footprint_pixels},
          {"rule",
           "area: pixels whose centre value differs from their mean by more than the tolerance at "
           "the start, and the terminator's, are predicted by k x k sub-samples, k from "
           "samples_per_side up to max_samples_per_side as their curvature needs; point: centre "
           "samples only"},
          {"tolerance", r.footprint_tolerance},
          {"tolerance_rule",
           "the selection's (2e-5 of the value), raised to a hundredth of the pixel noise over the "
           "median value, at most 1e-4, where noise hides the difference"}};
}

json FitBlock(const FitResult& r, const FitOptions& options, bool colored) {
  return {{"status", StatusBlock(r, colored)},
          {"converged", r.converged},
          {"eta_decision", EtaDecision(r)},
          {"eta_roots", r.eta_roots},
          {"uncertainty_parts", UncertaintyParts(r, colored)},
          {"rmse", r.rmse},
          {"pixels", r.pixels},
          {"saturated_pixels", r.saturated_pixels},
          {"specular_fraction", r.specular_fraction},
          {"tone",
           {{"other_decoding_ratio", r.tone_ratio},
            {"pixels", r.tone_pixels},
            {"rule",
             "relative RMS of the grid scan's best cell (m, eta, linear weights), pixels as "
             "decoded over decoded the other way (sRGB <-> linear); warned at 1.25 or more; 0: not "
             "tried (float input)"}}},
          {"aggregation", Aggregation(r)},
          {"highlight", Highlight(r)},
          {"iterations", r.iterations},
          {"circle_rounds", r.circle_rounds},
          {"termination", r.termination},
          {"initial_cost", r.initial_cost},
          {"final_cost", r.final_cost},
          {"start", ParameterValuesJson(r.start, colored, r.material.model)},
          {"initialization",
           options.initial
               ? (options.model == ModelKind::kCookTorrance2
                      ? "given, polished beside the grid scan's candidates (two lobes)"
                      : "given")
               : (options.model == ModelKind::kCookTorrance2
                      ? "grid scan of (m, eta), then of (m1, m2) at each eta basin, linear least "
                        "squares for ks1, ks2, kd, ambient"
                      : "grid scan of (m, eta), linear least squares for ks, kd, ambient")},
          {"grid_cells", r.grid_cells},
          {"rim_fraction", options.selection.rim_fraction},
          {"footprint", Footprint(r, options.selection)},
          {"loss", {{"kind", LossKindName(options.loss.kind)}, {"scale", options.loss.scale}}},
          {"fit_light", options.fit_light},
          {"seconds", r.seconds},
          {"timing",
           {{"select", r.timing.select},
            {"scan", r.timing.scan},
            {"polish", r.timing.polish},
            {"footprints", r.timing.footprints},
            {"solve", r.timing.solve},
            {"covariance", r.timing.covariance},
            {"eta", r.timing.eta},
            {"diagnose", r.timing.diagnose}}}};
}

json CircleJson(const Circle& c) {
  return {{"cx", c.cx_px}, {"cy", c.cy_px}, {"radius", c.radius_px}};
}

json Input(const FitResult& r, const FitOptions& options, const Observation& o, size_t k) {
  const Eigen::Vector3d l = k < r.lights.size() ? r.lights[k] : o.light.normalized();
  json input = {{"path", o.label},
                {"sphere", CircleJson(o.sphere)},
                {"light", JsonVector(l)},
                {"light_source", options.fit_light ? "fitted" : o.light_source},
                {"intensity", JsonVector(o.intensity)},
                {"colorspace", o.image ? ColorspaceName(o.image->decoded_as) : "unknown"},
                {"format", o.image ? PixelFormatName(o.image->source_format) : "unknown"}};
  if (o.image) {
    // What the file said of its colour space, and what the reader did.
    input["declared_colorspace"] = {
        {"oiio_colorspace", o.image->declared_colorspace},
        {"chromaticities",
         o.image->declared_chromaticities.empty() ? json(nullptr)
                                                  : json(o.image->declared_chromaticities)}};
    input["primaries"] = o.image->primaries;
  }
  if (k < r.circles.size() && !o.sphere_covariance.isZero(0.0)) {
    input["sphere_measured"] = input["sphere"];
    input["sphere"] = CircleJson(r.circles[k]);
    input["sphere_source"] =
        "estimated with the material from the measured circle (detection or mask) and the pixels";
    input["sphere_sigma"] =
        k < r.circle_sigma.size() ? JsonVector(r.circle_sigma[k]) : json(nullptr);
    input["sphere_measured_sigma"] =
        JsonVector(o.sphere_covariance.diagonal().cwiseMax(0.0).cwiseSqrt());
  }
  if (options.fit_light) {
    json fit = {{"start", JsonVector(o.light.normalized())},
                {"start_from", o.light_source},
                {"sigma_deg", k < r.light_sigma_deg.size() ? r.light_sigma_deg[k] : 0.0}};
    if (o.given_light) {
      fit["given"] = JsonVector(o.given_light->normalized());
      fit["angle_to_given_deg"] = AngleBetweenDegrees(l, *o.given_light);
    }
    input["light_fit"] = fit;
  }
  return input;
}

}  // namespace

json FitResultDocument(const FitResult& r,
                       const std::vector<Observation>& observations,
                       const FitOptions& options,
                       const ExportConversions& exports,
                       const ModelChoice* choice) {
  const bool colored = r.material.colored_specular;
  json j = MaterialDocument(r.material);
  j["exports"] = ExportsBlock(r.material, exports);
  json fixed = json::array();
  for (int i : r.fixed) fixed.push_back(MaterialParameterName(i, colored, r.material.model));
  j["fixed"] = fixed;
  j["uncertainty"] =
      r.covariance_ok ? ParameterValuesJson(r.sigma, colored, r.material.model) : json(nullptr);
  j["correlation"] = r.covariance_ok ? Correlation(r, colored) : json(nullptr);
  j["determined"] = Determined(r, colored);
  j["fit"] = FitBlock(r, options, colored);
  if (choice) j["fit"]["model_choice"] = ModelChoiceJson(*choice);
  j["warnings"] = r.warnings;
  json inputs = json::array();
  for (size_t k = 0; k < observations.size(); ++k)
    inputs.push_back(Input(r, options, observations[k], k));
  j["inputs"] = inputs;
  return j;
}

std::string FitResultJson(const FitResult& r,
                          const std::vector<Observation>& observations,
                          const FitOptions& options,
                          const ExportConversions& exports,
                          const ModelChoice* choice) {
  return DumpFiniteJson(FitResultDocument(r, observations, options, exports, choice));
}

std::optional<FitInputView> ReadFirstFitInput(const std::string& path) {
  std::ifstream in(path);
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.contains("inputs") || !j["inputs"].is_array() || j["inputs"].empty())
    return std::nullopt;
  const auto& first = j["inputs"][0];
  try {
    const auto& s = first.at("sphere");
    const auto& l = first.at("light");
    FitInputView view;
    view.sphere = {
        s.at("cx").get<double>(), s.at("cy").get<double>(), s.at("radius").get<double>()};
    view.light = {l.at(0).get<double>(), l.at(1).get<double>(), l.at(2).get<double>()};
    view.sphere.Check();
    return view;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

std::vector<Eigen::Vector3d> ReadMaterialLights(const std::string& path) {
  std::ifstream in(path);
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  std::vector<Eigen::Vector3d> lights;
  auto add = [&lights](const nlohmann::json& l) {
    if (!l.is_array() || l.size() != 3) return;
    const Eigen::Vector3d v(l[0].get<double>(), l[1].get<double>(), l[2].get<double>());
    if (v.allFinite() && v.norm() > 0) lights.push_back(v.normalized());
  };
  try {
    if (j.is_object() && j.contains("inputs") && j["inputs"].is_array()) {
      for (const auto& input : j["inputs"])
        if (input.contains("light")) add(input["light"]);
    } else if (j.is_object() && j.contains("render") && j["render"].contains("light")) {
      add(j["render"]["light"]);
    }
  } catch (const nlohmann::json::exception&) {
    return {};
  }
  return lights;
}

}  // namespace ctfit
