// `ctfit export` and `ctfit preview` through the real binary: each format
// checked by a parser of its own kind (the Khronos validator for glTF, an XML
// parser for Mitsuba and MaterialX, a stand-in bpy for Blender).
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "../support/run_command.h"

namespace {
namespace fs = std::filesystem;

using RunResult = ctfit::testing::CommandResult;
RunResult Shell(const std::string& command) { return ctfit::testing::RunShell(command); }
RunResult Ctfit(const std::string& args) { return ctfit::testing::RunCtfit(args); }

fs::path Dir() {
  const fs::path d = fs::temp_directory_path() / ("ctfit_export_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

const std::string kMaterial = std::string(CTFIT_SOURCE_DIR) + "/tests/export/plastic.json";

TEST(Export, GltfPassesTheKhronosValidator) {
  const fs::path out = Dir() / "plastic.gltf";
  const RunResult r = Ctfit("export " + kMaterial + " --to gltf -o " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("mismatch"), std::string::npos) << r.output;
  std::ifstream in(out);
  const auto j = nlohmann::json::parse(in);
  const auto& m = j["materials"][0];
  EXPECT_EQ(m["pbrMetallicRoughness"]["metallicFactor"], 0.0);
  EXPECT_NEAR(m["extensions"]["KHR_materials_ior"]["ior"].get<double>(), 1.5, 1e-9);
  EXPECT_GT(m["pbrMetallicRoughness"]["roughnessFactor"].get<double>(), 0.0);
  EXPECT_TRUE(m["extras"]["ctfit"].contains("mismatch"));
  const std::string modules = std::string(CTFIT_TOOLS_DIR) + "/node_modules";
  if (!fs::exists(modules + "/gltf-validator")) {
    GTEST_SKIP() << "gltf-validator is not installed in " << modules
                 << " (scripts/setup installs it where npm is)";
  }
  const RunResult v = Shell("node " + std::string(CTFIT_SOURCE_DIR) +
                            "/tests/export/validate_gltf.js " + modules + " " + out.string());
  EXPECT_EQ(v.code, 0) << v.output;
  EXPECT_NE(v.output.find("errors 0"), std::string::npos) << v.output;
}

TEST(Export, MitsubaAndMaterialXParseAsXml) {
  for (const std::string to : {"mitsuba", "materialx"}) {
    const fs::path out = Dir() / ("plastic_" + to + ".xml");
    const RunResult r = Ctfit("export " + kMaterial + " --to " + to + " -o " + out.string());
    ASSERT_EQ(r.code, 0) << r.output;
    // Python's XML parser; print the element the renderer reads.
    const std::string query = to == "mitsuba"
                                  ? "b=r.find('bsdf'); print(r.tag, b.get('type'), {e.get('name'): "
                                    "e.get('value') for e in b})"
                                  : "s=r.find('standard_surface'); print(r.tag, s.get('type'), "
                                    "{e.get('name'): e.get('value') for e in s})";
    const RunResult p =
        Shell("/usr/bin/python3 -c \"import xml.etree.ElementTree as E; r=E.parse('" +
              out.string() + "').getroot(); " + query + "\"");
    ASSERT_EQ(p.code, 0) << p.output;
    if (to == "mitsuba") {
      EXPECT_NE(p.output.find("scene roughplastic"), std::string::npos) << p.output;
      EXPECT_NE(p.output.find("'distribution': 'beckmann'"), std::string::npos) << p.output;
      EXPECT_NE(p.output.find("'alpha': '0.2'"), std::string::npos)
          << p.output;  // alpha = m exactly
      EXPECT_NE(p.output.find("'int_ior': '1.5'"), std::string::npos) << p.output;
    } else {
      EXPECT_NE(p.output.find("materialx surfaceshader"), std::string::npos) << p.output;
      EXPECT_NE(p.output.find("'specular_IOR': '1.5'"), std::string::npos) << p.output;
      EXPECT_NE(p.output.find("'specular_roughness'"), std::string::npos) << p.output;
    }
  }
}

TEST(Export, BlenderScriptSetsThePrincipledBsdfInBlender3And4) {
  const fs::path out = Dir() / "plastic.py";
  ASSERT_EQ(Ctfit("export " + kMaterial + " --to blender --name Plastic -o " + out.string()).code,
            0);
  for (const std::string version : {"3.6", "4.2"}) {
    const RunResult r =
        Shell("/usr/bin/python3 " + std::string(CTFIT_SOURCE_DIR) +
              "/tests/export/blender_mock.py " + out.string() + " " + version + " | tail -1");
    ASSERT_EQ(r.code, 0) << r.output;
    const auto j = nlohmann::json::parse(r.output);
    const auto& inputs = j["Plastic"]["inputs"];
    EXPECT_TRUE(j["Plastic"]["use_nodes"].get<bool>());
    EXPECT_NEAR(inputs["IOR"].get<double>(), 1.5, 1e-6) << version;
    EXPECT_EQ(inputs["Metallic"].get<double>(), 0.0);
    EXPECT_EQ(inputs["Base Color"].size(), 4u);
    EXPECT_TRUE(inputs.contains(version[0] == '3' ? "Specular" : "Specular IOR Level")) << r.output;
  }
}

// Colour is never lost: a material whose pi kd and 4 pi ks exceed 1 (the
// cream ball's kind) goes to every format with one scale for all channels,
// so each file's diffuse color has kd's channel ratios (to 1e-3: the files'
// six digits) and no input above 1 (Blender's specular input is its F0 =
// 0.08 Specular), and the scale is stated.
TEST(Export, EveryFormatKeepsTheHueWithOneScale) {
  const fs::path d = Dir();
  const fs::path material = d / "cream.json";
  ASSERT_EQ(Ctfit("render -q --m 0.25 --eta 1.5 --ks 0.4 --kd 0.62,0.52,0.34 --size 32 -o " +
                  (d / "cream.exr").string())
                .code,
            0);
  fs::rename(d / "cream.truth.json", material);
  const double kd[3] = {0.62, 0.52, 0.34};
  // Each format's diffuse color, as the renderer's own reader would take it.
  const std::pair<std::string, std::string> formats[] = {
      {"cream.gltf",
       "import json; m=json.load(open(F))['materials'][0]; "
       "print(*m['pbrMetallicRoughness']['baseColorFactor'][:3], "
       "m['extensions']['KHR_materials_specular']['specularFactor'])"},
      {"cream.xml",
       "import xml.etree.ElementTree as E; b=E.parse(F).getroot().find('bsdf'); "
       "v={e.get('name'): e.get('value') for e in b}; "
       "print(*v['diffuse_reflectance'].split(', '), v['specular_reflectance'].split(', ')[0])"},
      {"cream.mtlx",
       "import xml.etree.ElementTree as E; s=E.parse(F).getroot().find('standard_surface'); "
       "v={e.get('name'): e.get('value') for e in s}; print(*v['base_color'].split(','), "
       "v['specular'])"},
      {"cream.py",
       "import re; t=open(F).read(); "
       "k=float(re.search(r'SPECULAR_SCALE = (\\S+)', t).group(1)); "
       "f0=float(re.search(r'F0 = (\\S+)', t).group(1)); "
       "print(*re.search(r'BASE_COLOR = \\(([^)]*)\\)', t).group(1).split(', ')[:3], k * f0)"},
  };
  for (const auto& [file, query] : formats) {
    const fs::path out = d / file;
    const RunResult r = Ctfit("export " + material.string() + " -o " + out.string());
    ASSERT_EQ(r.code, 0) << r.output;
    EXPECT_NE(r.output.find("divided by"), std::string::npos)
        << "the scale is stated: " << r.output;
    const RunResult p = Shell("/usr/bin/python3 -c \"F='" + out.string() + "'; " + query + "\"");
    ASSERT_EQ(p.code, 0) << p.output;
    double c[3], specular;
    ASSERT_EQ(std::sscanf(p.output.c_str(), "%lf %lf %lf %lf", &c[0], &c[1], &c[2], &specular), 4)
        << p.output;
    for (int k = 0; k < 3; ++k) EXPECT_LE(c[k], 1.0) << file;
    EXPECT_LE(specular, 1.0) << file;
    for (int k = 1; k < 3; ++k) EXPECT_NEAR(c[k] / c[0], kd[k] / kd[0], 1e-3) << file;
  }
  // A hand scale too small for the material is a usage error naming the
  // smallest that fits; nothing is written.
  const RunResult small = Ctfit("export " + material.string() + " --albedo-scale 1.5 -o " +
                                (d / "small.gltf").string());
  EXPECT_EQ(small.code, 2) << small.output;
  EXPECT_NE(small.output.find("smallest scale that fits"), std::string::npos) << small.output;
  EXPECT_FALSE(fs::exists(d / "small.gltf"));
}

// The gltf-pbr model end to end through the binary: render a glTF material
// (read from its JSON), fit it with --model gltf-pbr, and export it to glTF,
// its own format: the file holds the fit's baseColor and roughness and the
// stated mismatch is 0.
TEST(Export, GltfPbrFitExportsToGltfExactly) {
  const fs::path d = Dir();
  const fs::path truth = d / "glossy.json";
  {
    std::ofstream out(truth);
    out << R"({"schema": "ctfit.material/1", "model": {"name": "gltf-pbr"},
      "parameters": {"roughness": 0.45, "ior": 1.5, "light_scale": 3.0,
                     "diffuse": [0.5, 0.3, 0.2], "ambient": [0, 0, 0]}})";
  }
  ASSERT_EQ(Ctfit("render -q --material " + truth.string() + " --size 160 -o " +
                  (d / "glossy.exr").string())
                .code,
            0);
  const RunResult fit =
      Ctfit("fit " + (d / "glossy.exr").string() + " --light 0.3,0.4,1 --model gltf-pbr -q -o " +
            (d / "glossy.fit.json").string());
  ASSERT_EQ(fit.code, 0) << fit.output;
  std::ifstream in(d / "glossy.fit.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["model"]["name"], "gltf-pbr");
  EXPECT_NEAR(j["parameters"]["roughness"].get<double>(), 0.45, 1e-3);
  const auto& base = j["derived"]["gltf"]["baseColorFactor"];
  const double expected[3] = {M_PI * 0.5 / 3, M_PI * 0.3 / 3, M_PI * 0.2 / 3};
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(base[c].get<double>(), expected[c], 2e-3);
  // One light: ior at its prior, said so.
  EXPECT_EQ(j["fit"]["status"]["ior"], "prior");
  EXPECT_LT(j["exports"]["gltf"]["mismatch"].get<double>(), 1e-9);
  const fs::path gltf = d / "glossy.gltf";
  const RunResult e = Ctfit("export " + (d / "glossy.fit.json").string() + " -o " + gltf.string());
  ASSERT_EQ(e.code, 0) << e.output;
  std::ifstream g(gltf);
  const auto doc = nlohmann::json::parse(g);
  const auto& m = doc["materials"][0];
  EXPECT_LT(m["extras"]["ctfit"]["mismatch"].get<double>(), 1e-9);
  EXPECT_NEAR(m["extras"]["ctfit"]["scale"].get<double>(), j["parameters"]["light_scale"], 1e-9);
  EXPECT_NEAR(m["pbrMetallicRoughness"]["roughnessFactor"].get<double>(),
              j["parameters"]["roughness"].get<double>(),
              1e-12);
  for (int c = 0; c < 3; ++c)
    EXPECT_NEAR(
        m["pbrMetallicRoughness"]["baseColorFactor"][c].get<double>(), base[c].get<double>(), 1e-9);
  // A Cook-Torrance option that the glTF model has no place for is refused.
  EXPECT_EQ(Ctfit("fit " + (d / "glossy.exr").string() +
                  " --light 0.3,0.4,1 --model gltf-pbr --colored-specular -q")
                .code,
            2);
}

// cook-torrance-2 end to end through the binary: render a two-lobe material
// (read from its JSON) under two lights, fit it with --model cook-torrance-2,
// and export and preview the fit.
TEST(Export, TwoLobeFitRendersFitsAndExports) {
  const fs::path d = Dir();
  const fs::path truth = d / "hazy.json";
  {
    std::ofstream out(truth);
    out << R"({"schema": "ctfit.material/1", "model": {"name": "cook-torrance-2"},
      "parameters": {"m1": 0.08, "m2": 0.35, "eta": 1.5, "ks1": 0.3, "ks2": 0.15,
                     "kd": [0.4, 0.3, 0.2], "ambient": [0, 0, 0]}})";
  }
  std::string images, lights;
  for (const std::string light : {"0.3,0.4,1", "-1,0.2,0.6"}) {
    const fs::path image = d / ("hazy" + std::to_string(images.size()) + ".exr");
    ASSERT_EQ(Ctfit("render -q --material " + truth.string() + " --light " + light +
                    " --size 200 -o " + image.string())
                  .code,
              0);
    images += " " + image.string();
    lights += " --light " + light;
  }
  const fs::path fitted = d / "hazy.fit.json";
  const RunResult fit =
      Ctfit("fit" + images + lights + " --model cook-torrance-2 -q -o " + fitted.string());
  ASSERT_EQ(fit.code, 0) << fit.output;
  std::ifstream in(fitted);
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["model"]["name"], "cook-torrance-2");
  const auto& p = j["parameters"];
  EXPECT_NEAR(p["m1"].get<double>(), 0.08, 2e-3);
  EXPECT_NEAR(p["m2"].get<double>(), 0.35, 1e-2);
  // The fit stops refining the detected circle once its step is under
  // 0.01 px (CirclesSettled); on this noiseless render 0.01 px of radius
  // moves ks1 by about 0.012 and the mixture's ks by 0.016 (ks1's sigma 0.065).
  EXPECT_NEAR(p["ks1"].get<double>(), 0.3, 2e-2);
  EXPECT_NEAR(p["ks2"].get<double>(), 0.15, 1e-2);
  EXPECT_NEAR(j["derived"]["w2"].get<double>(), 1.0 / 3.0, 2e-2);
  EXPECT_EQ(j["fit"]["status"]["m2"], "fitted");
  const auto& mixture = j["determined"]["mixture"];
  EXPECT_NEAR(mixture["ks"]["value"].get<double>(), 0.45, 2e-2);
  EXPECT_GT(mixture["w2"]["sigma"].get<double>(), 0.0);
  EXPECT_TRUE(std::isfinite(j["exports"]["gltf"]["mismatch"].get<double>()));
  const RunResult e = Ctfit("export " + fitted.string() + " -o " + (d / "hazy.gltf").string());
  ASSERT_EQ(e.code, 0) << e.output;
  const RunResult v = Ctfit("preview " + fitted.string() + " --light 0.3,0.4,1 -o " +
                            (d / "hazy.preview.png").string());
  ASSERT_EQ(v.code, 0) << v.output;
  EXPECT_TRUE(fs::exists(d / "hazy.preview.png"));
  // The two-lobe highlight is white: a per-channel one is refused.
  EXPECT_EQ(Ctfit("fit" + images + lights + " --model cook-torrance-2 --colored-specular -q").code,
            2);
}

TEST(Export, PreviewAloneAndBesideAPhoto) {
  const fs::path d = Dir();
  ASSERT_EQ(
      Ctfit("render --material " + kMaterial + " --size 160 -o " + (d / "photo.png").string()).code,
      0);
  ASSERT_EQ(Ctfit("fit " + (d / "photo.png").string() + " --light 0.3,0.4,1 -q -o " +
                  (d / "fit.json").string())
                .code,
            0);
  const RunResult alone = Ctfit("preview " + (d / "fit.json").string() + " --size 128 -o " +
                                (d / "alone.png").string());
  ASSERT_EQ(alone.code, 0) << alone.output;
  const RunResult beside = Ctfit("preview " + (d / "fit.json").string() + " --beside " +
                                 (d / "photo.png").string() + " -o " + (d / "beside.png").string());
  ASSERT_EQ(beside.code, 0) << beside.output;
  // Side by side: twice the photo's width plus a 4 px gap.
  const RunResult size = Shell("oiiotool --info " + (d / "beside.png").string());
  EXPECT_NE(size.output.find("324 x  160"), std::string::npos) << size.output;
  // Refusals: unknown format, output onto the input.
  EXPECT_EQ(Ctfit("export " + kMaterial + " --to obj").code, 2);
  EXPECT_NE(Ctfit("export " + kMaterial + " --to gltf -o " + kMaterial).code, 0);
  EXPECT_NE(Ctfit("preview " + (d / "fit.json").string() + " --beside " +
                  (d / "photo.png").string() + " -o " + (d / "photo.png").string())
                .code,
            0);
}

}  // namespace
