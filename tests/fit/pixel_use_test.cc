#include "ctfit/fit/pixel_use.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>

#include "../support/test_scenes.h"
#include "ctfit/fit/fit_material.h"

namespace ctfit {
namespace {

// A render with a clipped highlight (values above 1 marked saturated, as a
// camera's), a NaN, and a mask that hides the left quarter of the sphere.
Observation ClippedMaskedScene() {
  RenderOptions scene = testing::CentreSampledScene({0.3, 0.4, 1.0}, 64);
  Observation o =
      testing::RenderObservation(testing::MakeMaterial(0.2, 1.5, 1.5, {0.5, 0.3, 0.2}), scene);
  auto img = std::make_shared<Image>(*o.image);
  for (int row = 0; row < img->height; ++row) {
    for (int col = 0; col < img->width; ++col) {
      float* v = img->At(col, row);
      if (v[0] > 1 || v[1] > 1 || v[2] > 1) {
        for (int c = 0; c < 3; ++c) v[c] = std::min(v[c], 1.0f);
        img->saturated[img->PixelIndex(col, row)] = 1;
      }
    }
  }
  const int cx = int(scene.circle.cx_px), cy = int(scene.circle.cy_px);
  img->At(cx, cy + 10)[1] = std::numeric_limits<float>::quiet_NaN();
  auto mask = std::make_shared<std::vector<uint8_t>>(size_t(img->width) * img->height, 1);
  for (int row = 0; row < img->height; ++row)
    for (int col = 0; col < cx - 12; ++col) (*mask)[img->PixelIndex(col, row)] = 0;
  o.image = img;
  o.mask = mask;
  return o;
}

// The record names every pixel the selection took as used (or a lower
// bound where saturated), and each other one by the reason it was left out.
TEST(PixelUse, RecordsTheSelectionAndWhyTheRestWasLeftOut) {
  const Observation o = ClippedMaskedScene();
  PixelSelection selection;
  const PixelSamples samples = SelectPixels(o, 0, selection);
  const PixelUseMap use = RecordPixelUse(o, selection, samples, 1);
  EXPECT_EQ(use.Count(PixelUse::kUsed) + use.Count(PixelUse::kCensored), samples.size());
  EXPECT_GT(use.Count(PixelUse::kCensored), 10u);
  EXPECT_GT(use.Count(PixelUse::kMasked), 100u);
  EXPECT_EQ(use.Count(PixelUse::kNonFinite), 1u);
  EXPECT_GT(use.Count(PixelUse::kRim), 0u);
  EXPECT_EQ(use.Count(PixelUse::kUnsampled), 0u);
  EXPECT_EQ(use.At(int(o.sphere.cx_px), int(o.sphere.cy_px) + 10), PixelUse::kNonFinite);
  EXPECT_EQ(use.At(0, 0), PixelUse::kBackground);
  // Without censoring, the clipped pixels are left out as saturated.
  selection.censor_saturated = false;
  const PixelUseMap dropped = RecordPixelUse(o, selection, SelectPixels(o, 0, selection), 1);
  EXPECT_EQ(dropped.Count(PixelUse::kCensored), 0u);
  EXPECT_EQ(dropped.Count(PixelUse::kSaturated), use.Count(PixelUse::kCensored));
}

// A fit keeps the record of its own final samples: the pixels it reports
// using, and of them the saturated ones.
TEST(PixelUse, AFitRecordsThePixelsItUsed) {
  const Observation o = ClippedMaskedScene();
  FitOptions options;
  options.num_threads = 1;
  options.compute_covariance = false;
  const FitResult r = FitMaterial({o}, options);
  ASSERT_EQ(r.pixel_use.size(), 1u);
  const PixelUseMap& use = r.pixel_use[0];
  EXPECT_EQ(use.Count(PixelUse::kUsed) + use.Count(PixelUse::kCensored), r.pixels);
  EXPECT_EQ(use.Count(PixelUse::kCensored), r.saturated_pixels);
  EXPECT_GT(use.Count(PixelUse::kMasked), 0u);
}

}  // namespace
}  // namespace ctfit
