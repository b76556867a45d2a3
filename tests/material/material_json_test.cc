#include "ctfit/material/material_json.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "ctfit/material/conventions.h"
#include "ctfit/render/render_truth_json.h"

namespace ctfit {
namespace {

TEST(MaterialJson, TruthSidecarReadsBackAsTheSameMaterial) {
  Material m;
  m.m = 0.21;
  m.eta = 1.9;
  m.SetScalarKs(0.33);
  m.kd = {0.1, 0.2, 0.3};
  m.ambient = {0.01, 0.0, 0.02};
  m.fresnel_angle = FresnelAngle::kHalf;
  const std::string text = RenderTruthJson(m, RenderOptions(), "x.exr", "float linear");
  const Material back = ParseMaterialJson(text, "truth");
  EXPECT_EQ(back.ToVector(), m.ToVector());
  EXPECT_EQ(back.fresnel_angle, FresnelAngle::kHalf);
  const auto j = nlohmann::json::parse(text);
  EXPECT_EQ(j["schema"], kMaterialSchema);
  EXPECT_EQ(j["model"]["distribution"], "beckmann");
  EXPECT_EQ(j["model"]["formula"], kModelFormula);
  EXPECT_NEAR(j["derived"]["F0"].get<double>(), std::pow(0.9 / 2.9, 2), 1e-15);
}

TEST(MaterialJson, RejectsMalformedAndOutOfRangeDocumentsNamingTheProblem) {
  const std::pair<const char*, const char*> bad[] = {
      {"{", "not valid JSON"},
      {"[]", "not a JSON object"},
      {R"({"parameters": {"eta": 1.5, "ks": 0.1, "kd": [0.1,0.1,0.1]}})", "parameters.m"},
      {R"({"parameters": {"m": "rough", "eta": 1.5, "ks": 0.1, "kd": 0.1}})", "not a number"},
      {R"({"parameters": {"m": 0.3, "eta": 1.5, "ks": -0.1, "kd": 0.1}})", "ks"},
      {R"({"parameters": {"m": 0.3, "eta": 0.5, "ks": 0.1, "kd": 0.1}})", "eta"},
      {R"({"parameters": {"m": 0.3, "eta": 1.5, "ks": 0.1, "kd": [0.1, 0.2]}})", "kd"},
      {R"({"schema": "other/2", "parameters": {}})", "schema"},
      {R"({"model": {"fresnel_angle": "sideways"}, "parameters": {"m": 0.3, "eta": 1.5, "ks": 0.1, "kd": 0.1}})",
       "sideways"},
  };
  for (const auto& [text, expect] : bad) {
    try {
      ParseMaterialJson(text, "file.json");
      ADD_FAILURE() << "accepted " << text;
    } catch (const std::runtime_error& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("file.json"), std::string::npos) << what;
      EXPECT_NE(what.find(expect), std::string::npos) << what;
    }
  }
}

}  // namespace
}  // namespace ctfit
