// CompareLambertFits: which of two circles' normals explain a sphere's
// shading.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "../support/test_scenes.h"
#include "ctfit/detect/light_estimate.h"
#include "ctfit/render/render_sphere.h"

namespace ctfit {
namespace {

// A glossy sphere (its highlight must be left out of both fits alike) with
// pixel noise: the true circle's normals explain the shading better than
// those of a circle 0.4 px off, by far more than the screen's 3, and the
// comparison is the same whichever way round they are given; a circle
// against itself is a tie.
TEST(CompareLambertFits, TheTrueCircleExplainsTheShadingBetter) {
  RenderOptions o;
  o.width = o.height = 120;
  o.circle = {60.2, 59.7, 40.1};
  o.light = Eigen::Vector3d(0.3, 0.2, 0.93).normalized();
  o.noise_sigma = 0.004;
  o.seed = 11;
  const Image image =
      RenderSphere(testing::MakeMaterial(0.2, 1.5, 0.3, {0.5, 0.4, 0.3}, {0.0, 0.0, 0.0}), o);
  const Circle off{o.circle.cx_px + 0.3, o.circle.cy_px - 0.2, o.circle.radius_px - 0.2};
  const auto forward = CompareLambertFits(image, o.circle, off, o.light);
  const auto backward = CompareLambertFits(image, off, o.circle, o.light);
  const auto same = CompareLambertFits(image, o.circle, o.circle, o.light);
  ASSERT_TRUE(forward && backward && same);
  EXPECT_LT(forward->first_rms, forward->second_rms);
  EXPECT_LT(forward->z, -3.0);
  // The same pixels and marks whichever circle comes first.
  EXPECT_DOUBLE_EQ(backward->first_rms, forward->second_rms);
  EXPECT_DOUBLE_EQ(backward->second_rms, forward->first_rms);
  EXPECT_NEAR(backward->z, -forward->z, 1e-9 * std::abs(forward->z));
  EXPECT_DOUBLE_EQ(same->first_rms, same->second_rms);
  EXPECT_EQ(same->z, 0.0);
  // The true circle's residual is the noise's (0.004 per channel, less in
  // luminance), the highlight left out.
  EXPECT_LT(forward->first_rms, 0.006);
  std::printf("true circle %.5f, 0.4 px off %.5f, z %.1f\n",
              forward->first_rms,
              forward->second_rms,
              forward->z);
}

// Circles that share no pixels: nothing.
TEST(CompareLambertFits, NothingWithoutSharedPixels) {
  RenderOptions o;
  o.width = o.height = 60;
  o.circle = {30.0, 30.0, 20.0};
  o.light = {0.0, 0.0, 1.0};
  const Image image = RenderSphere(testing::MakeMaterial(0.2, 1.5, 0.3, {0.5, 0.4, 0.3}), o);
  EXPECT_FALSE(CompareLambertFits(image, {10.0, 10.0, 3.0}, {50.0, 50.0, 3.0}, o.light));
}

}  // namespace
}  // namespace ctfit
