// The text of each export file (writers.h): glTF, Mitsuba, MaterialX and a
// Blender script, each with ctfit's values and the mismatch as metadata.
#include "ctfit/export/writers.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "ctfit/material/conventions.h"
#include "ctfit/version.h"

namespace ctfit {
namespace {

using json = nlohmann::ordered_json;

std::string Num(double v) {
  char b[32];
  std::snprintf(b, sizeof(b), "%.6g", v);
  return b;
}

std::string Rgb(const Eigen::Vector3d& c, const char* sep = ", ") {
  return Num(c.x()) + sep + Num(c.y()) + sep + Num(c.z());
}

// The conversion keeps alpha in [1e-3, 1], so every target's roughness input
// is in its range [0, 1]; the clamp only guards the file.
double ClampedRoughness(const TargetParameters& p) { return std::clamp(p.roughness, 0.0, 1.0); }

// What the scale means for the file's user (conversion.h, "Scale").
std::string ScaleNote(const TargetParameters& p) {
  if (p.scale == 1.0 && !p.scale_by_hand) return "reflectances as fitted (scale 1)";
  return "reflectances divided by " + Num(p.scale) +
         (p.scale_by_hand ? " (--albedo-scale)" : " (automatic: the largest input, brought to 1)") +
         "; a light " + Num(p.scale) + " times as bright renders the fit's pixels";
}

std::string Provenance(const Material& m, const TargetParameters& p) {
  std::ostringstream s;
  if (m.model == ModelKind::kGltfPbr) {
    s << "ctfit " << kCtfitVersion << ": gltf-pbr roughness=" << Num(m.m) << " ior=" << Num(m.eta)
      << " light_scale=" << Num(m.ks.x()) << " diffuse=(" << Rgb(m.kd) << "); target ";
  } else if (m.model == ModelKind::kCookTorrance2) {
    s << "ctfit " << kCtfitVersion << ": Cook-Torrance two lobes m1=" << Num(m.m)
      << " m2=" << Num(m.m2) << " eta=" << Num(m.eta) << " ks1=" << Num(m.ks.x())
      << " ks2=" << Num(m.ks2) << " kd=(" << Rgb(m.kd)
      << ") fresnel_angle=" << FresnelAngleName(m.fresnel_angle) << "; target ";
  } else {
    s << "ctfit " << kCtfitVersion << ": Cook-Torrance m=" << Num(m.m) << " eta=" << Num(m.eta)
      << " ks=" << FormatKs(m, 6) << " kd=(" << Rgb(m.kd)
      << ") fresnel_angle=" << FresnelAngleName(m.fresnel_angle) << "; target ";
  }
  s << TargetModelName(p.model) << "; relative RMS mismatch " << Num(p.mismatch)
    << " of the sphere's pictures under " << p.mismatch_lights << " light"
    << (p.mismatch_lights == 1 ? "" : "s") << " (docs/conventions.md, Exports)"
    << (p.exact_factors_kept ? "; the exact factors, which matched better than the fit" : "")
    << "; " << ScaleNote(p);
  return s.str();
}

std::string Base64(const std::vector<uint8_t>& data) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (size_t i = 0; i < data.size(); i += 3) {
    const uint32_t b = (uint32_t(data[i]) << 16) |
                       (i + 1 < data.size() ? uint32_t(data[i + 1]) << 8 : 0) |
                       (i + 2 < data.size() ? uint32_t(data[i + 2]) : 0);
    out += k[(b >> 18) & 63];
    out += k[(b >> 12) & 63];
    out += i + 1 < data.size() ? k[(b >> 6) & 63] : '=';
    out += i + 2 < data.size() ? k[b & 63] : '=';
  }
  return out;
}

template <typename T>
void Append(std::vector<uint8_t>* buffer, const T& value) {
  uint8_t bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  buffer->insert(buffer->end(), bytes, bytes + sizeof(T));
}

// A UV sphere of radius 1: kRings x kSegments quads, the pole rows as
// triangles.
struct SphereMesh {
  std::vector<float> positions;   // x, y, z per vertex; on a unit sphere also the normals
  std::vector<uint16_t> indices;  // triangles, counter-clockwise seen from outside
};

SphereMesh UvSphere() {
  constexpr int kRings = 24, kSegments = 48;
  SphereMesh mesh;
  for (int r = 0; r <= kRings; ++r) {
    const double theta = M_PI * r / kRings;
    for (int s = 0; s <= kSegments; ++s) {
      const double phi = 2 * M_PI * s / kSegments;
      mesh.positions.push_back(float(std::sin(theta) * std::cos(phi)));
      mesh.positions.push_back(float(std::cos(theta)));
      mesh.positions.push_back(float(std::sin(theta) * std::sin(phi)));
    }
  }
  std::vector<uint16_t>& indices = mesh.indices;
  for (int r = 0; r < kRings; ++r) {
    for (int s = 0; s < kSegments; ++s) {
      const uint16_t a = uint16_t(r * (kSegments + 1) + s), b = uint16_t(a + kSegments + 1);
      // Counter-clockwise seen from outside (glTF front faces).
      if (r != 0) indices.insert(indices.end(), {a, uint16_t(a + 1), b});
      if (r != kRings - 1) indices.insert(indices.end(), {uint16_t(a + 1), uint16_t(b + 1), b});
    }
  }
  return mesh;
}

// The mesh as one glTF buffer: positions and normals (float32), then the
// indices (uint16), padded to a multiple of 4 bytes.
struct MeshBuffer {
  std::vector<uint8_t> bytes;
  size_t normals_offset = 0;
  size_t indices_offset = 0;
};

MeshBuffer PackMesh(const SphereMesh& mesh) {
  MeshBuffer buffer;
  for (float v : mesh.positions) Append(&buffer.bytes, v);
  buffer.normals_offset = buffer.bytes.size();
  for (float v : mesh.positions) Append(&buffer.bytes, v);  // unit sphere: normal = position
  buffer.indices_offset = buffer.bytes.size();
  for (uint16_t i : mesh.indices) Append(&buffer.bytes, i);
  while (buffer.bytes.size() % 4) buffer.bytes.push_back(0);
  return buffer;
}

// The glTF material: pbrMetallicRoughness with KHR_materials_ior and
// KHR_materials_specular (conversion.h says how the layer's scale k maps
// onto specularFactor and specularColorFactor), ctfit's values as extras.
json GltfMaterial(const Material& material, const TargetParameters& p, const std::string& name) {
  const Eigen::Vector3d& base = p.albedo;
  const double specular_factor = std::min(p.specular, 1.0),
               specular_color = std::max(p.specular, 1.0);
  json m;
  m["name"] = name;
  m["pbrMetallicRoughness"] = {{"baseColorFactor", {base.x(), base.y(), base.z(), 1.0}},
                               {"metallicFactor", 0.0},
                               {"roughnessFactor", ClampedRoughness(p)}};
  m["extensions"]["KHR_materials_ior"] = {{"ior", p.ior}};
  const Eigen::Vector3d color = specular_color * p.specular_tint;
  m["extensions"]["KHR_materials_specular"] = {
      {"specularFactor", specular_factor},
      {"specularColorFactor", {color.x(), color.y(), color.z()}}};
  m["extras"]["ctfit"] = {{"provenance", Provenance(material, p)},
                          {"mismatch", p.mismatch},
                          {"scale", p.scale},
                          {"scale_source", p.scale_by_hand ? "--albedo-scale" : "automatic"},
                          {"alpha", p.alpha},
                          {"f0", p.f0}};
  return m;
}

// Accessors 0, 1, 2 (positions, normals, indices) on buffer views 0, 1, 2.
json MeshAccessors(const SphereMesh& mesh) {
  const size_t vertices = mesh.positions.size() / 3;
  return json::array(
      {{{"bufferView", 0},
        {"componentType", 5126},
        {"count", vertices},
        {"type", "VEC3"},
        {"min", {-1.0, -1.0, -1.0}},
        {"max", {1.0, 1.0, 1.0}}},
       {{"bufferView", 1}, {"componentType", 5126}, {"count", vertices}, {"type", "VEC3"}},
       {{"bufferView", 2},
        {"componentType", 5123},
        {"count", mesh.indices.size()},
        {"type", "SCALAR"}}});
}

json MeshBufferViews(const MeshBuffer& buffer, size_t index_count) {
  return json::array(
      {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", buffer.normals_offset}, {"target", 34962}},
       {{"buffer", 0},
        {"byteOffset", buffer.normals_offset},
        {"byteLength", buffer.indices_offset - buffer.normals_offset},
        {"target", 34962}},
       {{"buffer", 0},
        {"byteOffset", buffer.indices_offset},
        {"byteLength", index_count * 2},
        {"target", 34963}}});
}

// What each writer reads: the material, its converted parameters, its name.
struct ExportSubject {
  const Material& material;
  const TargetParameters& p;
  const std::string& name;
};
std::string GltfDocument(const ExportSubject& subject);
std::string MitsubaXml(const ExportSubject& subject);
std::string MaterialXDocument(const ExportSubject& subject);
std::string BlenderScript(const ExportSubject& subject);

// The formats `ctfit export` writes: name, file extension, the target model
// they are converted to, and the writer.
struct FormatInfo {
  ExportFormat format;
  const char* name;
  const char* extension;
  TargetModel target;
  std::string (*write)(const ExportSubject&);
};

const FormatInfo kFormats[] = {
    {ExportFormat::kGltf, "gltf", ".gltf", TargetModel::kGltf, GltfDocument},
    {ExportFormat::kMitsuba, "mitsuba", ".xml", TargetModel::kRoughPlastic, MitsubaXml},
    {ExportFormat::kMaterialX,
     "materialx",
     ".mtlx",
     TargetModel::kStandardSurface,
     MaterialXDocument},
    {ExportFormat::kBlender, "blender", ".py", TargetModel::kBlenderPrincipled, BlenderScript},
};

// Nothing for a value outside the enum.
const FormatInfo* Find(ExportFormat f) {
  for (const FormatInfo& info : kFormats)
    if (info.format == f) return &info;
  return nullptr;
}

}  // namespace

ExportFormat ParseExportFormat(const std::string& name) {
  std::string names;
  for (const FormatInfo& info : kFormats) {
    if (name == info.name) return info.format;
    names += (names.empty() ? "" : ", ") + std::string(info.name);
  }
  throw std::invalid_argument("unknown export format '" + name + "' (" + names + ")");
}

const char* ExportFormatName(ExportFormat f) {
  const FormatInfo* info = Find(f);
  return info ? info->name : "?";
}

const char* ExportExtension(ExportFormat f) {
  const FormatInfo* info = Find(f);
  return info ? info->extension : "";
}

TargetModel TargetFor(ExportFormat f) {
  const FormatInfo* info = Find(f);
  return info ? info->target : TargetModel::kGltf;
}

namespace {

std::string GltfDocument(const ExportSubject& subject) {
  const auto& [material, p, name] = subject;
  const SphereMesh mesh = UvSphere();
  const MeshBuffer buffer = PackMesh(mesh);
  json doc;
  doc["asset"] = {{"version", "2.0"}, {"generator", std::string("ctfit ") + kCtfitVersion}};
  doc["extensionsUsed"] = {"KHR_materials_ior", "KHR_materials_specular"};
  doc["scene"] = 0;
  doc["scenes"] = json::array({{{"nodes", {0}}}});
  doc["nodes"] = json::array({{{"name", name + "_sphere"}, {"mesh", 0}}});
  doc["meshes"] = json::array({{{"name", "sphere"},
                                {"primitives",
                                 json::array({{{"attributes", {{"POSITION", 0}, {"NORMAL", 1}}},
                                               {"indices", 2},
                                               {"material", 0}}})}}});
  doc["materials"] = json::array({GltfMaterial(material, p, name)});
  doc["accessors"] = MeshAccessors(mesh);
  doc["bufferViews"] = MeshBufferViews(buffer, mesh.indices.size());
  doc["buffers"] =
      json::array({{{"byteLength", buffer.bytes.size()},
                    {"uri", "data:application/octet-stream;base64," + Base64(buffer.bytes)}}});
  return doc.dump(2) + "\n";
}

// The XML declaration and a comment with the material's provenance.
std::string XmlProlog(const ExportSubject& subject, const char* declaration) {
  return std::string("<?xml ") + declaration + "?>\n<!-- " +
         Provenance(subject.material, subject.p) + " -->\n";
}

std::string MitsubaXml(const ExportSubject& subject) {
  const auto& [material, p, name] = subject;
  std::ostringstream s;
  s << XmlProlog(subject, "version=\"1.0\" encoding=\"utf-8\"")
    << "<!-- alpha = m exactly (Mitsuba's Beckmann alpha is the RMS slope); specular_reflectance "
       "is 4 pi ks ("
    << Rgb(4 * M_PI * material.ks)
    << ") refitted for Smith G and Fresnel at v.h; diffuse_reflectance is pi kd refitted "
       "for the interface's transmission -->\n"
    << "<scene version=\"3.0.0\">\n"
    << "  <bsdf type=\"roughplastic\" id=\"" << name << "\">\n"
    << "    <string name=\"distribution\" value=\"beckmann\"/>\n"
    << "    <float name=\"alpha\" value=\"" << Num(p.alpha) << "\"/>\n"
    << "    <float name=\"int_ior\" value=\"" << Num(p.ior) << "\"/>\n"
    << "    <float name=\"ext_ior\" value=\"1\"/>\n"
    << "    <boolean name=\"nonlinear\" value=\"false\"/>\n"
    << "    <rgb name=\"diffuse_reflectance\" value=\"" << Rgb(p.albedo) << "\"/>\n"
    << "    <rgb name=\"specular_reflectance\" value=\"" << Rgb(p.specular * p.specular_tint)
    << "\"/>\n"
    << "  </bsdf>\n"
    << "</scene>\n";
  return s.str();
}

std::string MaterialXDocument(const ExportSubject& subject) {
  const auto& [material, p, name] = subject;
  std::ostringstream s;
  s << XmlProlog(subject, "version=\"1.0\"") << "<materialx version=\"1.38\">\n"
    << "  <standard_surface name=\"SR_" << name << "\" type=\"surfaceshader\">\n"
    << "    <input name=\"base\" type=\"float\" value=\"1\"/>\n"
    << "    <input name=\"base_color\" type=\"color3\" value=\"" << Rgb(p.albedo, ",") << "\"/>\n"
    << "    <input name=\"metalness\" type=\"float\" value=\"0\"/>\n"
    << "    <input name=\"specular\" type=\"float\" value=\"" << Num(p.specular) << "\"/>\n"
    << "    <input name=\"specular_color\" type=\"color3\" value=\"" << Rgb(p.specular_tint, ",")
    << "\"/>\n"
    << "    <input name=\"specular_roughness\" type=\"float\" value=\"" << Num(ClampedRoughness(p))
    << "\"/>\n"
    << "    <input name=\"specular_IOR\" type=\"float\" value=\"" << Num(p.ior) << "\"/>\n"
    << "  </standard_surface>\n"
    << "  <surfacematerial name=\"" << name << "\" type=\"material\">\n"
    << "    <input name=\"surfaceshader\" type=\"surfaceshader\" nodename=\"SR_" << name << "\"/>\n"
    << "  </surfacematerial>\n"
    << "</materialx>\n";
  return s.str();
}

std::string BlenderScript(const ExportSubject& subject) {
  const auto& [material, p, name] = subject;
  // A metal's coloured F0 is its Base Color under Metallic 1 (conversion.h).
  const Eigen::Vector3d base =
      p.metallic ? Eigen::Vector3d(p.specular * p.f0 * p.specular_tint) : p.albedo;
  std::ostringstream s;
  s << "# Creates the ctfit material '" << name
    << "' (Principled BSDF). Run: blender -b --python THIS.py\n"
    << "# " << Provenance(material, p) << "\n"
    << "import bpy\n\n"
    << "NAME = " << nlohmann::json(name).dump() << "\n"
    << "BASE_COLOR = (" << Rgb(base) << ", 1.0)\n"
    << "ROUGHNESS = " << Num(ClampedRoughness(p))
    << "  # GGX alpha = roughness^2 = " << Num(p.alpha) << "\n"
    << "IOR = " << Num(p.ior) << "\n"
    << "METALLIC = " << (p.metallic ? "1.0  # a metal: Base Color is its coloured F0" : "0.0")
    << "\n"
    << "SPECULAR_SCALE = " << Num(p.metallic ? 1.0 : p.specular)
    << "  # F0's factor: 3.x Specular = F0 x this / 0.08 (Cycles 3.4: F0 = 0.08 Specular)\n"
    << "F0 = " << Num(p.f0) << "\n"
    << "SCALE = " << Num(p.scale) << "  # " << ScaleNote(p) << "\n"
    << "SPECULAR_TINT = (" << Rgb(p.specular_tint)
    << ", 1.0)  # ks per channel over its luminance\n\n"
    << "material = bpy.data.materials.get(NAME) or bpy.data.materials.new(NAME)\n"
    << "material.use_nodes = True\n"
    << "bsdf = material.node_tree.nodes.get(\"Principled BSDF\")\n"
    << "bsdf.inputs[\"Base Color\"].default_value = BASE_COLOR\n"
    << "bsdf.inputs[\"Metallic\"].default_value = METALLIC\n"
    << "bsdf.inputs[\"Roughness\"].default_value = ROUGHNESS\n"
    << "bsdf.inputs[\"IOR\"].default_value = IOR\n"
    << "if bpy.app.version >= (4, 0, 0):\n"
    << "    # 4.x (Principled v2, not what the conversion was fitted to: it fits 3.4's\n"
    << "    # formulas): F0 from IOR, scaled by 2 x 'Specular IOR Level'.\n"
    << "    bsdf.inputs[\"Specular IOR Level\"].default_value = 0.5 * SPECULAR_SCALE\n"
    << "    bsdf.inputs[\"Specular Tint\"].default_value = SPECULAR_TINT\n"
    << "else:\n"
    << "    # 3.x: 'Specular' sets F0 = 0.08 x Specular for dielectrics (0.5 is F0 = 0.04).\n"
    << "    bsdf.inputs[\"Specular\"].default_value = F0 * SPECULAR_SCALE / 0.08\n"
    << "    # 3.x's 'Specular Tint' only blends toward the base color: a colored\n"
    << "    # ks (SPECULAR_TINT) has no exact input there.\n"
    << "material[\"ctfit\"] = " << nlohmann::json(Provenance(material, p)).dump() << "\n"
    << "print(\"ctfit: material\", NAME, \"created\")\n";
  return s.str();
}

}  // namespace

std::string ExportText(ExportFormat f,
                       const Material& material,
                       const std::string& name,
                       const ConversionOptions& options) {
  const TargetParameters p = ConvertMaterial(material, TargetFor(f), options);
  const FormatInfo* info = Find(f);
  return info ? info->write({material, p, name}) : "";
}

}  // namespace ctfit
