// ks per color channel (--colored-specular, issue 4): metals have a colored
// highlight that one scalar ks cannot fit. Round trips recover each channel's
// ks; a dielectric fitted per channel comes back neutral; the JSON says which
// it is and reads back the same material.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "../support/test_scenes.h"
#include "ctfit/export/export_conversions.h"
#include "ctfit/fit/fit_material.h"
#include "ctfit/fit/fit_result_json.h"
#include "ctfit/fit/initialize.h"
#include "ctfit/geometry/sphere.h"
#include "ctfit/material/material_json.h"

namespace ctfit {
namespace {

// A gold-like metal: high index, warm highlight, little diffuse.
Material Gold() {
  Material m = testing::MakeMaterial(0.15, 4.0, 0.5, {0.05, 0.04, 0.02}, {0.01, 0.008, 0.004});
  m.ks = {0.9, 0.6, 0.25};
  m.colored_specular = true;
  return m;
}

RenderOptions Scene(const Eigen::Vector3d& light, int size = 160) {
  return testing::CentreSampledScene(light, size);
}

FitOptions Colored() {
  FitOptions options;
  options.selection.footprint_samples = 1;  // centre-sampled renders
  options.colored_specular = true;
  options.light_sigma_deg = 0.0;  // and their exact lights
  return options;
}

TEST(ColoredSpecular, LinearPartSolvesEachChannelsKs) {
  std::vector<double> diffuse, specular, value;
  for (int i = 0; i < 200; ++i) {
    const double d = i / 199.0, s = std::pow(d, 8.0);
    diffuse.push_back(d);
    specular.push_back(s);
    value.push_back(0.01 + 0.05 * d + 0.9 * s);
    value.push_back(0.02 + 0.04 * d + 0.6 * s);
    value.push_back(0.03 + 0.02 * d + 0.25 * s);
  }
  MaterialVector p{};
  EXPECT_NEAR(
      SolveLinearPart(diffuse, specular, value, {}, &p, /*colored_specular=*/true), 0.0, 1e-18);
  EXPECT_NEAR(p[kParamKs], 0.9, 1e-9);
  EXPECT_NEAR(p[kParamKsG], 0.6, 1e-9);
  EXPECT_NEAR(p[kParamKsB], 0.25, 1e-9);
  EXPECT_NEAR(p[kParamKdB], 0.02, 1e-9);
  // One scalar ks cannot: it leaves an error, and its three slots agree.
  MaterialVector q{};
  EXPECT_GT(SolveLinearPart(diffuse, specular, value, {}, &q, false), 1e-3);
  EXPECT_EQ(q[kParamKsG], q[kParamKs]);
  EXPECT_EQ(q[kParamKsB], q[kParamKs]);
}

TEST(ColoredSpecular, NoiselessMetalRoundTripRecoversEveryChannel) {
  const Material truth = Gold();
  // Two lights: with one, eta and the ks amplitudes trade off more.
  const Eigen::Vector3d lights[] = {{0.3, 0.4, 1.0}, {-0.5, 0.1, 1.0}};
  std::vector<Observation> obs;
  for (const Eigen::Vector3d& l : lights)
    obs.push_back(testing::RenderObservation(truth, Scene(l)));
  for (const bool wrong_start : {false, true}) {
    SCOPED_TRACE(wrong_start ? "wrong start" : "grid scan");
    FitOptions options = Colored();
    if (wrong_start) {
      Material start = testing::MakeMaterial(0.3, 1.8, 0.2, {0.2, 0.2, 0.2}, {0.05, 0.05, 0.05});
      start.colored_specular = true;  // a neutral start: every channel's ks off by 50-250%
      options.initial = start;
    }
    const FitResult r = FitMaterial(obs, options);
    ASSERT_TRUE(r.usable);
    EXPECT_TRUE(r.material.colored_specular);
    const MaterialVector got = r.material.ToVector(), want = truth.ToVector();
    for (int i = 0; i < kNumMaterialParameters; ++i) {
      const double tolerance = i >= kParamKdR ? 1e-5 : 1e-4 * want[i];
      EXPECT_NEAR(got[i], want[i], tolerance) << MaterialParameterName(i);
    }
    EXPECT_LT(r.rmse, 1e-6);
    ASSERT_TRUE(r.covariance_ok);
    for (int c = 0; c < 3; ++c) EXPECT_GT(r.sigma[KsParameter(c)], 0.0);
  }
  // The scalar model cannot explain a colored highlight: its best fit
  // leaves residuals four orders above the per-channel one.
  FitOptions scalar = Colored();
  scalar.colored_specular = false;
  const FitResult s = FitMaterial(obs, scalar);
  EXPECT_GT(s.rmse, 1e-3);
  EXPECT_EQ(s.material.ks.x(), s.material.ks.y());
}

TEST(ColoredSpecular, ADielectricFittedPerChannelComesBackNeutral) {
  const Material truth = testing::MakeMaterial(0.25, 1.6, 0.4, {0.5, 0.3, 0.2}, {0.01, 0.01, 0.01});
  std::vector<Observation> obs;
  int seed = 5;
  for (const Eigen::Vector3d& l :
       {Eigen::Vector3d(0.3, 0.4, 1.0), Eigen::Vector3d(-0.5, 0.1, 1.0)}) {
    RenderOptions o = Scene(l, 192);
    o.noise_sigma = 0.005;
    o.seed = seed++;
    obs.push_back(testing::RenderObservation(truth, o));
  }
  const FitResult r = FitMaterial(obs, Colored());
  ASSERT_TRUE(r.usable);
  ASSERT_TRUE(r.covariance_ok);
  std::printf(
      "neutral dielectric, ks per channel: %.4f %.4f %.4f (sigma %.4f %.4f %.4f), eta %.3f\n",
      r.material.ks.x(),
      r.material.ks.y(),
      r.material.ks.z(),
      r.sigma[kParamKs],
      r.sigma[kParamKsG],
      r.sigma[kParamKsB],
      r.material.eta);
  // Each channel within 3 sigma of the truth's one value. The channels share
  // m and eta, so their ratios are better determined than ks itself: within 1%.
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(r.material.ks[c], 0.4, 3 * r.sigma[KsParameter(c)]) << "channel " << c;
    EXPECT_NEAR(r.material.ks[c] / r.material.ks.mean(), 1.0, 0.01) << "channel " << c;
  }
}

TEST(ColoredSpecular, HoldsAFixedChannelAndRefusesPerChannelFixesForScalarKs) {
  const Material truth = Gold();
  const Observation obs = testing::RenderObservation(truth, Scene({0.3, 0.4, 1.0}));
  FitOptions options = Colored();
  options.fixed[kParamKsG] = 0.6;
  options.fixed[kParamEta] = 4.0;
  const FitResult r = FitMaterial({obs}, options);
  EXPECT_EQ(r.material.ks.y(), 0.6);
  EXPECT_NEAR(r.material.ks.x(), 0.9, 1e-4);
  EXPECT_NEAR(r.material.ks.z(), 0.25, 1e-4);
  EXPECT_EQ(r.sigma[kParamKsG], 0.0);

  FitOptions scalar;
  scalar.fixed[kParamKsB] = 0.3;
  EXPECT_THROW(scalar.Check(), std::invalid_argument);
  FitOptions start;
  start.initial = truth;  // colored, for a scalar fit
  EXPECT_THROW(start.Check(), std::invalid_argument);
}

TEST(ColoredSpecular, JsonSaysPerChannelAndReadsBack) {
  const Material truth = Gold();
  const Observation obs = testing::RenderObservation(truth, Scene({0.3, 0.4, 1.0}));
  FitOptions options = Colored();
  options.fixed[kParamEta] = 4.0;
  const FitResult r = FitMaterial({obs}, options);
  const auto j =
      nlohmann::json::parse(FitResultJson(r, {obs}, options, ConvertForExports(r.material)));
  EXPECT_EQ(j["model"]["specular_color"], "per-channel");
  ASSERT_TRUE(j["parameters"]["ks"].is_array());
  EXPECT_NEAR(j["parameters"]["ks"][2].get<double>(), 0.25, 1e-4);
  ASSERT_TRUE(j["uncertainty"]["ks"].is_array());
  EXPECT_EQ(j["correlation"]["order"].size(), 11u);
  EXPECT_EQ(j["correlation"]["order"][3], "ks_g");
  EXPECT_EQ(j["fixed"][0], "eta");
  const Material back =
      ParseMaterialJson(FitResultJson(r, {obs}, options, ConvertForExports(r.material)), "memory");
  EXPECT_TRUE(back.colored_specular);
  EXPECT_EQ(back.ks, r.material.ks);

  // Scalar ks: a number, and nine parameters in the correlation.
  FitOptions scalar = Colored();
  scalar.colored_specular = false;
  const Material plastic = testing::MakeMaterial(0.25, 1.6, 0.4, {0.5, 0.3, 0.2});
  const Observation p = testing::RenderObservation(plastic, Scene({0.3, 0.4, 1.0}));
  const FitResult s = FitMaterial({p}, scalar);
  const auto k =
      nlohmann::json::parse(FitResultJson(s, {p}, scalar, ConvertForExports(s.material)));
  EXPECT_EQ(k["model"]["specular_color"], "scalar");
  EXPECT_TRUE(k["parameters"]["ks"].is_number());
  EXPECT_TRUE(k["uncertainty"]["ks"].is_number());
  EXPECT_EQ(k["correlation"]["order"].size(), 9u);
  EXPECT_EQ(k["correlation"]["order"][2], "ks");
  EXPECT_FALSE(
      ParseMaterialJson(FitResultJson(s, {p}, scalar, ConvertForExports(s.material)), "memory")
          .colored_specular);
}

}  // namespace
}  // namespace ctfit

namespace ctfit {
namespace {

// Per-channel ks with fitted lights (the autodiff residual's 11-slot block):
// lights started 3 degrees off come back within 0.1 degree, ks per channel
// within 1e-3.
TEST(ColoredSpecular, FitsWithUnknownLightDirections) {
  const Material truth = Gold();
  const Eigen::Vector3d lights[] = {Eigen::Vector3d(0.3, 0.4, 1.0).normalized(),
                                    Eigen::Vector3d(-0.5, 0.1, 1.0).normalized()};
  std::vector<Observation> obs;
  for (const Eigen::Vector3d& l : lights) {
    Observation o = testing::RenderObservation(truth, Scene(l));
    const Eigen::Vector3d axis = l.cross(Eigen::Vector3d::UnitX()).normalized();
    o.light = Eigen::AngleAxisd(3.0 * M_PI / 180.0, axis) * l;
    obs.push_back(o);
  }
  FitOptions options = Colored();
  options.fit_light = true;
  const FitResult r = FitMaterial(obs, options);
  ASSERT_TRUE(r.usable);
  for (size_t k = 0; k < 2; ++k)
    EXPECT_LT(AngleBetweenDegrees(r.lights[k], lights[k]), 0.1) << "light " << k;
  for (int c = 0; c < 3; ++c)
    EXPECT_NEAR(r.material.ks[c], truth.ks[c], 1e-3 * truth.ks[c]) << "channel " << c;
  EXPECT_NEAR(r.material.m, truth.m, 1e-3 * truth.m);
}

}  // namespace
}  // namespace ctfit
