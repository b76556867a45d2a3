#pragma once
// Reading a material from the JSON ctfit writes (schema "ctfit.material/1",
// documented key by key in docs/material-json.md); material_json_blocks.h
// writes it. nlohmann-json stays behind this interface.

#include <string>

#include "ctfit/material/material.h"

namespace ctfit {

inline constexpr const char* kMaterialSchema = "ctfit.material/1";

// Reads "parameters" and "model.fresnel_angle" from a material JSON. Throws
// std::runtime_error "PATH: problem" for unreadable files, malformed JSON,
// missing keys, wrong types or values out of range.
Material ReadMaterialJson(const std::string& path);
Material ParseMaterialJson(const std::string& text, const std::string& label);

}  // namespace ctfit
