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

// A complete glTF 2.0 asset: one material, and a UV sphere (normals, with its
// buffer embedded as a data URI) that shows it in any viewer.
std::string GltfDocument(const Material& material,
                         const TargetParameters& p,
                         const std::string& name);
// A Mitsuba 3 scene fragment with one roughplastic BSDF (id = name).
std::string MitsubaXml(const Material& material,
                       const TargetParameters& p,
                       const std::string& name);
// A MaterialX 1.38 document: a standard_surface and its surfacematerial.
std::string MaterialXDocument(const Material& material,
                              const TargetParameters& p,
                              const std::string& name);
// A Python script for `blender -b --python`: creates a Principled BSDF
// material called `name` (Blender 3.x and 4.x input names both handled).
std::string BlenderScript(const Material& material,
                          const TargetParameters& p,
                          const std::string& name);

std::string ExportText(ExportFormat f, const Material& material, const std::string& name);

}  // namespace ctfit
