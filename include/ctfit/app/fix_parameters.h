#pragma once
// Holding parameters at given values: "--fix NAME=VALUE" as the CLI, batch
// manifests and Python take it.

#include <string>

#include "ctfit/brdf/models.h"
#include "ctfit/fit/fit_material.h"

namespace ctfit {

// Applies "eta=1.5", "kd=0.5,0.3,0.2", "kd_r=0.5"; with colored_specular
// also "ks=0.9,0.6,0.4" and "ks_g=0.6" (and "ks=0.5" holds all three
// channels). Throws UsageError naming the text and the model's parameters.
void ApplyFix(const std::string& text,
              bool colored_specular,
              ModelKind model,
              FixedParameters* fixed);

}  // namespace ctfit
