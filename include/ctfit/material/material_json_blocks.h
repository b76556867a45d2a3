#pragma once
// The blocks every ctfit material document opens with, as JSON values, for
// the writers of documents that embed a material (fit/fit_result_json.h,
// render/render_truth_json.h). Their targets link nlohmann-json themselves.

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>

#include "ctfit/material/material.h"

namespace ctfit {

// "schema", "ctfit_version", "model" (names, formula and conventions),
// "parameters" and "derived" (F0), in that order.
nlohmann::ordered_json MaterialDocument(const Material& material);

// [x, y, z]
nlohmann::ordered_json JsonVector(const Eigen::Vector3d& v);

// ks as the "parameters" block writes it: a number, or [r, g, b] for a
// material with colored specular.
nlohmann::ordered_json KsJson(const Eigen::Vector3d& ks, bool colored_specular);

// One value per parameter of the material's model, grouped as the JSON
// writes them (kd and ambient as [r, g, b]; ks a number or [r, g, b]); slots
// the model does not report are left out.
nlohmann::ordered_json ParameterValuesJson(const MaterialVector& values,
                                           bool colored_specular,
                                           ModelKind model);

// The document's text, two-space indented with a final newline. Throws
// std::runtime_error if any number in it is NaN or Inf (such a document
// would not read back).
std::string DumpFiniteJson(const nlohmann::ordered_json& document);

}  // namespace ctfit
