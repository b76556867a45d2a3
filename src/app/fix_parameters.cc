// "NAME=VALUE" into the fixed parameters of a fit, by the model's names.
#include "ctfit/app/fix_parameters.h"

#include "ctfit/app/errors.h"
#include "ctfit/material/conventions.h"
#include "ctfit/material/material.h"
#include "ctfit/util/parse.h"

namespace ctfit {

void ApplyFix(const std::string& text,
              bool colored_specular,
              ModelKind model,
              FixedParameters* fixed) {
  const size_t eq = text.find('=');
  if (eq == std::string::npos) {
    throw UsageError("--fix " + text + ": expected NAME=VALUE (e.g. eta=1.5)");
  }
  const std::string name = text.substr(0, eq);
  const std::string value = text.substr(eq + 1);
  const bool per_channel_ks = name == "ks_r" || name == "ks_g" || name == "ks_b" ||
                              (name == "ks" && value.find(',') != std::string::npos);
  if (per_channel_ks && !colored_specular) {
    throw UsageError("--fix " + text +
                     ": ks per channel needs --colored-specular (or fix the scalar ks)");
  }
  // A group of three slots (kd, ambient, per-channel ks) takes R,G,B.
  std::string names;
  for (const ParameterGroup& g : ParameterGroups(colored_specular, model)) {
    names += (names.empty() ? "" : ", ") + std::string(g.name);
    if (name != g.name || g.slots.size() != 3) continue;
    const Eigen::Vector3d rgb = ParseRgb(value, "--fix " + name);
    for (int c = 0; c < 3; ++c) (*fixed)[size_t(g.slots[size_t(c)])] = rgb[c];
    return;
  }
  const auto index = MaterialParameterFromName(name, model);
  if (!index) {
    throw UsageError("--fix " + text + ": unknown parameter '" + name + "' of the " +
                     ModelKindName(model) + " model (" + names + ", or one channel: " +
                     MaterialParameterName(kParamKdR, colored_specular, model) + ", ...)");
  }
  (*fixed)[*index] = ParseNumber(value, "--fix " + name);
}

}  // namespace ctfit
