#pragma once
// The truth sidecar `ctfit render` writes beside its image: the material
// document (material_json.h), so it reads back with ReadMaterialJson, plus a
// "render" block with every option used.

#include <string>

#include "ctfit/material/material.h"
#include "ctfit/render/render_sphere.h"

namespace ctfit {

// `encoding` says how the image's pixels are stored (e.g. "uint8 sRGB-encoded").
// Throws std::runtime_error if any number in it would be NaN or Inf.
std::string RenderTruthJson(const Material& material,
                            const RenderOptions& options,
                            const std::string& image_path,
                            const std::string& encoding);

}  // namespace ctfit
