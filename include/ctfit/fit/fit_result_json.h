#pragma once
// The JSON `ctfit fit` writes: the material document (material_json.h, schema
// "ctfit.material/1", docs/material-json.md) with the fit's uncertainty,
// diagnostics and inputs, and what preview reads back from it.

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "ctfit/export/export_conversions.h"
#include "ctfit/fit/fit_material.h"
#include "ctfit/fit/model_choice.h"
#include "ctfit/fit/observation.h"
#include "ctfit/geometry/sphere.h"

namespace ctfit {

// The fit's document; `exports` is ConvertForExports(result.material),
// listed under "exports". Throws std::runtime_error if any number in it
// would be NaN or Inf (such a fit is a failure, not a result).
// `choice`: how --model auto chose the model (fit.model_choice), if it did.
// The same document before it is written, for callers that add blocks of
// their own (the reference sphere's) before DumpFiniteJson.
nlohmann::ordered_json FitResultDocument(const FitResult& result,
                                         const std::vector<Observation>& observations,
                                         const FitOptions& options,
                                         const ExportConversions& exports,
                                         const ModelChoice* choice = nullptr);

std::string FitResultJson(const FitResult& result,
                          const std::vector<Observation>& observations,
                          const FitOptions& options,
                          const ExportConversions& exports,
                          const ModelChoice* choice = nullptr);

// Where the first picture of a fit saw its sphere, and its light.
struct FitInputView {
  Circle sphere;
  Eigen::Vector3d light;
};

// The first input of the fit-result JSON at `path`, if it has a valid one (a
// truth or hand-written material JSON has none).
std::optional<FitInputView> ReadFirstFitInput(const std::string& path);

// The lights a material JSON was made under: each input's of a fit result,
// or a truth JSON's render.light; empty when it records none (a
// hand-written material) or they cannot be read.
std::vector<Eigen::Vector3d> ReadMaterialLights(const std::string& path);

}  // namespace ctfit
