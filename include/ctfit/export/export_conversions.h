#pragma once
// The conversions a fit result lists under "exports" (fit_result_json.h):
// ctfit's material in the four target models (conversion.h).

#include "ctfit/export/conversion.h"
#include "ctfit/material/material.h"

namespace ctfit {

struct ExportConversions {
  TargetParameters gltf;              // TargetModel::kGltf
  TargetParameters standard_surface;  // TargetModel::kStandardSurface
  TargetParameters rough_plastic;     // TargetModel::kRoughPlastic
  TargetParameters blender;           // TargetModel::kBlenderPrincipled
};

// ConvertMaterial for each target, judged under `options.lights` (the
// fit's). They are independent fits, so they run side by side on their own
// threads. Deterministic.
ExportConversions ConvertForExports(const Material& material,
                                    const ConversionOptions& options = {});

}  // namespace ctfit
