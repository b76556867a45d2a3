// Aggregating smooth pixels (AggregateSmoothPixels) for large images: fewer
// residual samples, the same material.
#include <gtest/gtest.h>

#include "../support/test_scenes.h"
#include "ctfit/fit/fit_material.h"

namespace ctfit {
namespace {

TEST(Aggregation, BlocksOfSmoothPixelsFitTheSameMaterial) {
  const Material truth = testing::MakeMaterial(0.15, 1.6, 0.5, {0.5, 0.3, 0.2});
  RenderOptions o;
  o.width = o.height = 512;
  o.circle = {256.3, 255.8, 204.6};
  o.light = {-0.4, 0.5, 1.0};
  o.noise_sigma = 0.004;
  const Observation obs = testing::RenderObservation(truth, o);
  FitOptions full;
  full.selection.max_full_resolution_pixels = 0;  // never aggregate
  FitOptions aggregated;
  aggregated.selection.max_full_resolution_pixels = 30'000;  // 4 x 4 blocks here
  const FitResult a = FitMaterial({obs}, full);
  const FitResult b = FitMaterial({obs}, aggregated);
  ASSERT_TRUE(a.usable && b.usable && a.covariance_ok && b.covariance_ok);
  EXPECT_EQ(a.aggregation, 1);
  EXPECT_EQ(a.samples, a.pixels);
  EXPECT_EQ(b.aggregation, 4);
  EXPECT_EQ(b.pixels, a.pixels);          // the same camera pixels are represented
  EXPECT_LT(b.samples, a.samples / 3);    // by far fewer samples
  const MaterialVector pa = a.material.ToVector(), pb = b.material.ToVector();
  for (int i = 0; i < kNumMaterialParameters; ++i) {
    // Averaging changes the noise each sample sees, not the model: the two
    // fits agree to well inside one sigma.
    EXPECT_LE(std::abs(pa[i] - pb[i]), 0.5 * a.sigma[i] + 1e-9) << MaterialParameterName(i);
    EXPECT_NEAR(b.sigma[i], a.sigma[i], 0.25 * a.sigma[i] + 1e-12) << MaterialParameterName(i);
  }
  EXPECT_NEAR(b.rmse, a.rmse, 0.05 * a.rmse);
}

}  // namespace
}  // namespace ctfit
