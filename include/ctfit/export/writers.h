#pragma once
// The files `ctfit export` writes: the converted parameters (conversion.h)
// in each renderer's own format, with ctfit's values and the remaining
// mismatch as metadata. Each function returns the file's text.

#include <string>

#include "ctfit/export/conversion.h"
#include "ctfit/material/material.h"

namespace ctfit {

enum class ExportFormat { kGltf, kMitsuba, kMaterialX, kBlender };

// "gltf", "mitsuba", "materialx", "blender"; throws std::invalid_argument.
ExportFormat ParseExportFormat(const std::string& name);
const char* ExportFormatName(ExportFormat f);
const char* ExportExtension(ExportFormat f);  // ".gltf", ".xml", ".mtlx", ".py"
TargetModel TargetFor(ExportFormat f);

// The document for format f: a complete glTF 2.0 asset with a UV sphere that
// shows the material in any viewer; a Mitsuba 3 roughplastic BSDF (id = name);
// a MaterialX 1.38 standard_surface with its surfacematerial; or a Python
// script for `blender -b --python` that creates a Principled BSDF material
// called `name` (Blender 3.x and 4.x input names both handled). `options`:
// the lights the conversion is judged under and its scale (conversion.h).
std::string ExportText(ExportFormat f,
                       const Material& material,
                       const std::string& name,
                       const ConversionOptions& options = {});

}  // namespace ctfit
