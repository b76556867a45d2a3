#pragma once
// The material JSON ctfit writes and reads (schema "ctfit.material/1",
// documented key by key in docs/material-json.md). nlohmann-json stays behind
// this interface.

#include <string>
#include <vector>

#include "ctfit/fit/fit_material.h"
#include "ctfit/fit/observation.h"
#include "ctfit/material/material.h"
#include "ctfit/render/render_sphere.h"

namespace ctfit {

inline constexpr const char* kMaterialSchema = "ctfit.material/1";

// The JSON `ctfit fit` writes. Throws std::runtime_error if any number in it
// would be NaN or Inf (such a fit is a failure, not a result).
std::string FitResultJson(const FitResult& result,
                          const std::vector<Observation>& observations,
                          const FitOptions& options);

// The truth sidecar `ctfit render` writes: the same schema (so it reads back
// with ReadMaterialJson) plus a "render" block with every option used.
std::string RenderTruthJson(const Material& material,
                            const RenderOptions& options,
                            const std::string& image_path,
                            const std::string& encoding);

// Reads "parameters" and "model.fresnel_angle" from a material JSON. Throws
// std::runtime_error "PATH: problem" for unreadable files, malformed JSON,
// missing keys, wrong types or values out of range.
Material ReadMaterialJson(const std::string& path);
Material ParseMaterialJson(const std::string& text, const std::string& label);

}  // namespace ctfit
