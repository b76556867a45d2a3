// Aggregating smooth pixels (AggregateSmoothPixels) for large images: fewer
// residual samples, the same material.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <tuple>

#include "../support/test_scenes.h"
#include "ctfit/fit/fit_material.h"
#include "ctfit/fit/large_selection.h"
#include "ctfit/fit/pixel_block_residual.h"
#include "ctfit/geometry/sphere.h"

namespace ctfit {
namespace {

// With given lights, and with fitted ones (started 2 degrees off): the
// aggregated samples' diffuse term under a moving light is their members'
// mean n.l (PixelSamples::mean_normal_length).
void ExpectAggregationFitsTheSameMaterial(bool fit_light) {
  SCOPED_TRACE(fit_light ? "fitted light" : "given light");
  const Material truth = testing::MakeMaterial(0.15, 1.6, 0.5, {0.5, 0.3, 0.2});
  RenderOptions o;
  o.width = o.height = 512;
  o.circle = {256.3, 255.8, 204.6};
  o.light = {-0.4, 0.5, 1.0};
  o.noise_sigma = 0.004;
  Observation obs = testing::RenderObservation(truth, o);
  if (fit_light) {
    const Eigen::Vector3d l = o.light.normalized();
    obs.light =
        Eigen::AngleAxisd(2.0 * M_PI / 180.0, l.cross(Eigen::Vector3d::UnitX()).normalized()) * l;
  }
  FitOptions full;
  full.fit_light = fit_light;
  full.selection.max_full_resolution_pixels = 0;  // never aggregate
  FitOptions aggregated = full;
  aggregated.selection.max_full_resolution_pixels = 30'000;  // 4 x 4 blocks here
  const FitResult a = FitMaterial({obs}, full);
  const FitResult b = FitMaterial({obs}, aggregated);
  ASSERT_TRUE(a.usable && b.usable && a.covariance_ok && b.covariance_ok);
  EXPECT_EQ(a.aggregation, 1);
  EXPECT_EQ(a.samples, a.pixels);
  EXPECT_EQ(b.aggregation, 4);
  EXPECT_EQ(b.pixels, a.pixels);        // the same camera pixels are represented
  EXPECT_LT(b.samples, a.samples / 3);  // by far fewer samples
  const MaterialVector pa = a.material.ToVector(), pb = b.material.ToVector();
  for (int i = 0; i < kNumMaterialParameters; ++i) {
    // Averaging changes the noise each sample sees, not the model: the two
    // fits agree to well inside one sigma.
    EXPECT_LE(std::abs(pa[i] - pb[i]), 0.5 * a.sigma[i] + 1e-9) << MaterialParameterName(i);
    EXPECT_NEAR(b.sigma[i], a.sigma[i], 0.25 * a.sigma[i] + 1e-12) << MaterialParameterName(i);
  }
  EXPECT_NEAR(b.rmse, a.rmse, 0.05 * a.rmse);
  if (fit_light) {
    ASSERT_EQ(a.lights.size(), 1u);
    ASSERT_EQ(b.lights.size(), 1u);
    EXPECT_LT(AngleBetweenDegrees(a.lights[0], b.lights[0]), 0.5 * a.light_sigma_deg[0]);
    EXPECT_NEAR(b.light_sigma_deg[0], a.light_sigma_deg[0], 0.25 * a.light_sigma_deg[0]);
    EXPECT_LT(AngleBetweenDegrees(b.lights[0], o.light), 3 * b.light_sigma_deg[0] + 0.01);
  }
}

TEST(Aggregation, BlocksOfSmoothPixelsFitTheSameMaterial) {
  ExpectAggregationFitsTheSameMaterial(false);
}

TEST(Aggregation, BlocksOfSmoothPixelsFitTheSameMaterialAndLight) {
  ExpectAggregationFitsTheSameMaterial(true);
}

// The one-pass selection for large inputs gives the samples SelectPixels
// followed by AggregateSmoothPixels gives: the same pixels, blocks and
// values, in another order. On a sphere with a highlight, a masked-out
// patch, saturated and non-finite pixels, so every rule is exercised.
TEST(Aggregation, OnePassSelectionEqualsSelectThenAggregate) {
  const Material truth = testing::MakeMaterial(0.12, 1.6, 0.6, {0.5, 0.3, 0.2});
  RenderOptions o;
  o.width = 300;
  o.height = 260;
  o.circle = {150.4, 131.7, 118.2};
  o.light = {-0.4, 0.5, 1.0};
  o.noise_sigma = 0.004;
  Observation obs = testing::RenderObservation(truth, o);
  auto image = std::make_shared<Image>(*obs.image);
  for (int row = 40; row < 50; ++row) image->At(120, row)[1] = std::nanf("");
  for (size_t i = 0; i < image->saturated.size(); ++i)
    image->saturated[i] = image->rgb[3 * i] > 0.9f;
  obs.image = image;
  auto mask = std::make_shared<std::vector<uint8_t>>(size_t(o.width) * o.height, 1);
  for (int row = 150; row < 175; ++row)
    for (int col = 60; col < 90; ++col) (*mask)[size_t(row) * o.width + col] = 0;
  obs.mask = mask;
  ASSERT_GT(std::count(image->saturated.begin(), image->saturated.end(), uint8_t(1)), 20);

  const PixelSelection selection;
  for (const int k : {3, 4}) {
    PixelSamples two_pass = SelectPixels(obs, 0, selection);
    const size_t pixels = two_pass.size();
    const size_t saturated =
        size_t(std::count(two_pass.censored.begin(), two_pass.censored.end(), uint8_t(1)));
    const size_t blocks = AggregateSmoothPixels(obs, truth, k, 1e-4, &two_pass);
    const AggregatedSelection one_pass = SelectAggregatedPixels(obs, 0, selection, truth, k, 1e-4);
    EXPECT_EQ(one_pass.pixels, pixels);
    EXPECT_EQ(one_pass.saturated_pixels, saturated);
    EXPECT_EQ(one_pass.aggregated_blocks, blocks);
    EXPECT_GT(blocks, 1000u);
    ASSERT_EQ(one_pass.samples.size(), two_pass.size());
    auto key = [](const PixelSamples& s, size_t i) {
      return std::make_tuple(s.row[i], s.col[i], s.weight[i]);
    };
    auto order = [&](const PixelSamples& s) {
      std::vector<size_t> idx(s.size());
      for (size_t i = 0; i < idx.size(); ++i) idx[i] = i;
      std::sort(idx.begin(), idx.end(), [&](size_t a, size_t b) { return key(s, a) < key(s, b); });
      return idx;
    };
    const std::vector<size_t> a = order(one_pass.samples), b = order(two_pass);
    const PixelSamples &p = one_pass.samples, &q = two_pass;
    for (size_t j = 0; j < a.size(); ++j) {
      const size_t i = a[j], m = b[j];
      ASSERT_EQ(key(p, i), key(q, m)) << "sample " << j;
      ASSERT_EQ(p.censored[i], q.censored[m]);
      ASSERT_NEAR(p.nx[i], q.nx[m], 1e-12);
      ASSERT_NEAR(p.nz[i], q.nz[m], 1e-12);
      ASSERT_NEAR(p.n_dot_l[i], q.n_dot_l[m], 1e-12);
      ASSERT_NEAR(p.n_dot_h[i], q.n_dot_h[m], 1e-12);
      for (int c = 0; c < 3; ++c) ASSERT_NEAR(p.value[3 * i + c], q.value[3 * m + c], 1e-12);
    }
  }
}

// The start's subset of a large input: every selected pixel on the grid,
// and all the brightest ones at full resolution, far fewer than all.
TEST(Aggregation, SubsetKeepsTheGridAndEveryBrightPixel) {
  const Material truth = testing::MakeMaterial(0.05, 1.6, 0.6, {0.5, 0.3, 0.2});
  RenderOptions o;
  o.width = o.height = 400;
  o.circle = {200.2, 199.6, 170.3};
  o.light = {0.3, 0.2, 1.0};
  const Observation obs = testing::RenderObservation(truth, o);
  const PixelSamples all = SelectPixels(obs, 0, {});
  const PixelSamples subset = SelectPixelSubset(obs, 0, {}, 5, 0.01);
  EXPECT_LT(subset.size(), all.size() / 10);
  double brightest = 0;
  for (size_t i = 0; i < all.size(); ++i)
    brightest = std::max(brightest, all.value[3 * i] + all.value[3 * i + 1] + all.value[3 * i + 2]);
  size_t on_grid = 0, bright = 0;
  for (size_t i = 0; i < all.size(); ++i) {
    on_grid += all.col[i] % 5 == 0 && all.row[i] % 5 == 0;
    bright += all.value[3 * i] + all.value[3 * i + 1] + all.value[3 * i + 2] > 0.9 * brightest;
  }
  size_t subset_grid = 0, subset_bright = 0;
  for (size_t i = 0; i < subset.size(); ++i) {
    subset_grid += subset.col[i] % 5 == 0 && subset.row[i] % 5 == 0;
    subset_bright +=
        subset.value[3 * i] + subset.value[3 * i + 1] + subset.value[3 * i + 2] > 0.9 * brightest;
  }
  EXPECT_EQ(subset_grid, on_grid);
  EXPECT_EQ(subset_bright, bright);  // the highlight's core, whole
  EXPECT_GT(bright, 20u);
  EXPECT_EQ(CountCandidatePixels(obs, {}) >= all.size(), true);
  EXPECT_LT(CountCandidatePixels(obs, {}), all.size() + 4 * 170);
}

// Under a fitted light an aggregated sample is predicted from its stored
// (unit) normal: its diffuse term must still be the members' mean n.l, as
// the given-light residual has it (n_dot_l holds that mean). At the truth on
// a noiseless render both leave only the aggregation's own specular
// tolerance (the two paths place the block's specular slightly differently:
// the given light's with the members' mean n.l in G and F, the fitted one's
// with the mean normal's; they differ by as much as each is off); without the mean normal's length
// the fitted-light residual of 6 x 6 blocks was 40 times larger (0.0106 against 0.00026, measured).
TEST(Aggregation, AggregatedSamplesUnderAFittedLightAreAsGoodAsUnderAGivenOne) {
  const Material truth = testing::MakeMaterial(0.3, 1.6, 0.2, {0.6, 0.4, 0.3}, {0.0, 0.0, 0.0});
  RenderOptions o;
  o.supersamples = 1;
  o.width = o.height = 160;
  o.circle = {80.3, 79.8, 64.0};
  o.light = {-0.6, 0.2, 0.5};
  const Observation obs = testing::RenderObservation(truth, o);
  const AggregatedSelection a = SelectAggregatedPixels(obs, 0, {}, truth, 6, 1e-4);
  ASSERT_GT(a.aggregated_blocks, 100u);
  const Parameterization param(1.0, false, false);
  std::unique_ptr<ceres::CostFunction> cost(PixelBlockResidual::Create(
      {&a.samples, 0, a.samples.size(), FresnelAngle::kIncidence, param, {}}, true));
  MaterialVector x = truth.ToVector();
  Eigen::Vector3d light = o.light.normalized();
  const double* blocks[] = {x.data(), light.data()};
  std::vector<double> r(3 * a.samples.size());
  ASSERT_TRUE(cost->Evaluate(blocks, r.data(), nullptr));
  double worst_block = 0;
  for (size_t i = 0; i < a.samples.size(); ++i) {
    if (a.samples.weight[i] <= 1) continue;
    for (int c = 0; c < 3; ++c) worst_block = std::max(worst_block, std::abs(r[3 * i + c]));
  }
  std::unique_ptr<ceres::CostFunction> given(PixelBlockResidual::Create(
      {&a.samples, 0, a.samples.size(), FresnelAngle::kIncidence, param}));
  std::vector<double> g(3 * a.samples.size());
  ASSERT_TRUE(given->Evaluate(blocks, g.data(), nullptr));
  double worst_given = 0, worst_pixel = 0;
  for (size_t i = 0; i < a.samples.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      if (a.samples.weight[i] > 1)
        worst_given = std::max(worst_given, std::abs(g[3 * i + c]));
      else
        worst_pixel = std::max(worst_pixel, std::abs(r[3 * i + c]));
    }
  }
  double worst_difference = 0;
  for (size_t i = 0; i < r.size(); ++i)
    worst_difference = std::max(worst_difference, std::abs(r[i] - g[i]));
  std::printf(
      "largest aggregated residual at the truth: fitted light %.3g, given light %.3g (pixels "
      "%.3g); "
      "largest difference %.3g\n",
      worst_block,
      worst_given,
      worst_pixel,
      worst_difference);
  EXPECT_LT(worst_pixel, 1e-6);
  EXPECT_LT(worst_block, 1.2 * worst_given);
}

}  // namespace
}  // namespace ctfit
