// The one-line and per-parameter summaries of a fit, with each parameter's
// verdict (fit_summary.h).
#include "ctfit/fit/fit_summary.h"

#include <cstdio>
#include <vector>

#include "ctfit/util/enum_names.h"

namespace ctfit {
namespace {

std::string Number(double v) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.4g", v);
  return text;
}

std::string Group(const std::vector<double>& v) {
  if (v.size() == 1) return Number(v[0]);
  return "(" + Number(v[0]) + ", " + Number(v[1]) + ", " + Number(v[2]) + ")";
}

// One parameter group: its value(s), then what the fit says of them.
std::string Describe(const FitResult& r, const std::string& name, const std::vector<int>& slots) {
  const MaterialVector p = r.material.ToVector();
  std::vector<double> values, sigmas;
  for (int i : slots) {
    values.push_back(p[i]);
    sigmas.push_back(r.sigma[i]);
  }
  std::string out = name + " " + Group(values);
  // Verdicts: one for the group when its channels agree, else per channel.
  bool same = true;
  for (int i : slots) same = same && r.status[i] == r.status[slots[0]];
  // What the line says of a parameter that has no sigma of its own.
  static constexpr EnumName<ParameterStatus> kSaid[] = {
      {ParameterStatus::kFixed, "fixed"},
      {ParameterStatus::kPrior, "prior: not determined by these images"},
      {ParameterStatus::kBound, "held at 0"}};
  auto verdict = [&](ParameterStatus s) -> std::string { return NameOf(s, kSaid, ""); };
  const bool any_sigma = r.covariance_ok && [&] {
    for (int i : slots) {
      const ParameterStatus s = r.status[i];
      if (s == ParameterStatus::kFitted || s == ParameterStatus::kConditional ||
          s == ParameterStatus::kAmbiguous) {
        return true;
      }
    }
    return false;
  }();
  if (any_sigma) out += " ± " + Group(sigmas);
  std::vector<std::string> notes;
  if (same) {
    const std::string v = verdict(r.status[slots[0]]);
    if (!v.empty()) notes.push_back(v);
  } else {
    for (size_t c = 0; c < slots.size(); ++c) {
      const std::string v = verdict(r.status[slots[c]]);
      if (!v.empty()) notes.push_back(std::string(1, "rgb"[c]) + " " + v);
    }
  }
  if (r.status[slots[0]] == ParameterStatus::kConditional) {
    const Eigen::Vector3d& a = r.specular_reflectance;
    const Eigen::Vector3d& s = r.specular_reflectance_sigma;
    const bool per_channel = slots.size() == 3;
    const bool gltf = r.material.model == ModelKind::kGltfPbr;
    const bool two_lobes = r.material.model == ModelKind::kCookTorrance2;
    std::string measured =
        std::string(gltf        ? "conditional on ior's prior; measured: light_scale·F("
                    : two_lobes ? "conditional on eta's prior; measured: (ks1+ks2)·F("
                                : "conditional on eta's prior; measured: ks·F(") +
        Number(r.reference_cosine) +
        ") = " + (per_channel ? Group({a[0], a[1], a[2]}) : Number(a[0]));
    if (r.covariance_ok)
      measured += " ± " + (per_channel ? Group({s[0], s[1], s[2]}) : Number(s[0]));
    notes.push_back(measured);
  }
  if (r.status[slots[0]] == ParameterStatus::kAmbiguous) {
    std::string also = "ambiguous: also";
    for (double e : r.eta_roots) also += " " + Number(e);
    notes.push_back(also + " fit alike");
  }
  if (!r.covariance_ok && any_sigma) notes.push_back("no sigma: covariance rank deficient");
  if (!notes.empty()) {
    out += " (";
    for (size_t k = 0; k < notes.size(); ++k) out += (k ? "; " : "") + notes[k];
    out += ")";
  }
  return out;
}

}  // namespace

std::vector<std::string> ParameterSummaries(const FitResult& r) {
  const bool colored = r.material.colored_specular;
  std::vector<std::string> out;
  for (const ParameterGroup& g : ParameterGroups(colored, r.material.model))
    out.push_back(Describe(r, g.name, g.slots));
  return out;
}

std::string FitSummary(const FitResult& r) {
  std::string out;
  for (const std::string& part : ParameterSummaries(r)) out += part + ", ";
  char tail[256];
  std::snprintf(tail,
                sizeof(tail),
                "rmse %.3g, %zu px, %d iterations (%s), %.2f s",
                r.rmse,
                r.pixels,
                r.iterations,
                r.converged ? "converged" : r.termination.c_str(),
                r.seconds);
  return out + tail;
}

}  // namespace ctfit
