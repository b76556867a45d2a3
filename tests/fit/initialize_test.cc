#include "ctfit/fit/initialize.h"

#include <gtest/gtest.h>

#include "../support/test_scenes.h"

namespace ctfit {
namespace {

TEST(SolveLinearPart, RecoversExactLinearParametersForKnownShape) {
  std::vector<double> diffuse, specular, value;
  for (int i = 0; i < 200; ++i) {
    const double d = i / 199.0, s = std::exp(-10.0 * (1 - d) * (1 - d));
    diffuse.push_back(d);
    specular.push_back(s);
    value.push_back(0.01 + 0.5 * d + 0.3 * s);
    value.push_back(0.02 + 0.4 * d + 0.3 * s);
    value.push_back(0.03 + 0.2 * d + 0.3 * s);
  }
  MaterialVector p{};
  const double sse = SolveLinearPart(diffuse, specular, value, {}, &p);
  EXPECT_NEAR(sse, 0.0, 1e-18);
  EXPECT_NEAR(p[kParamKs], 0.3, 1e-9);
  EXPECT_NEAR(p[kParamKdG], 0.4, 1e-9);
  EXPECT_NEAR(p[kParamAmbientB], 0.03, 1e-9);
}

TEST(SolveLinearPart, KeepsParametersNonNegativeAndHonoursFixedValues) {
  std::vector<double> diffuse, specular, value;
  for (int i = 0; i < 100; ++i) {
    const double d = i / 99.0;
    diffuse.push_back(d);
    specular.push_back(d * d);
    for (int c = 0; c < 3; ++c) value.push_back(0.5 * d - 0.2 * d * d);  // would want ks < 0
  }
  MaterialVector p{};
  FixedParameters fixed;
  fixed[kParamAmbientR] = 0.0;
  SolveLinearPart(diffuse, specular, value, fixed, &p);
  for (int i = kParamKs; i < kNumMaterialParameters; ++i) EXPECT_GE(p[i], 0.0) << i;
  EXPECT_EQ(p[kParamAmbientR], 0.0);
}

TEST(GridScan, StartsNearTheTruthOfARender) {
  const Material truth = testing::MakeMaterial(0.12, 1.5, 0.6, {0.3, 0.5, 0.4});
  RenderOptions o;
  o.width = o.height = 128;
  o.circle = {64, 64, 50};
  const Observation obs = testing::RenderObservation(truth, o);
  const GridScanResult scan =
      InitializeByGridScan({SelectPixels(obs, 0, {})}, {}, FresnelAngle::kIncidence);
  EXPECT_NEAR(scan.start[kParamM], 0.12, 0.12 * 0.15);
  EXPECT_NEAR(scan.start[kParamKdG], 0.5, 0.05);
  EXPECT_GT(scan.cells, 100);
}

}  // namespace
}  // namespace ctfit
