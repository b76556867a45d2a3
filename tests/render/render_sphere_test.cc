#include "ctfit/render/render_sphere.h"

#include <gtest/gtest.h>

namespace ctfit {
namespace {

Material Plastic() {
  Material m;
  m.m = 0.3;
  m.eta = 1.5;
  m.SetScalarKs(0.4);
  m.kd = {0.5, 0.3, 0.2};
  m.ambient = {0.02, 0.02, 0.02};
  return m;
}

TEST(RenderSphere, InteriorPixelsEqualTheModelAtThePixelCentre) {
  RenderOptions o;
  o.supersamples = 1;
  o.width = o.height = 64;
  o.circle = {32, 32, 25};
  const Image img = RenderSphere(Plastic(), o);
  const Eigen::Vector3d l = o.light.normalized();
  for (int row = 10; row < 54; row += 7) {
    for (int col = 10; col < 54; col += 7) {
      if (!PixelInsideCircle(o.circle, col, row)) continue;
      const Eigen::Vector2d p = PixelCenter(col, row);
      const Eigen::Vector3d expect =
          ShadeMaterial(Plastic(), *SphereNormalAt(o.circle, p.x(), p.y()), l, {1, 1, 1});
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(img.At(col, row)[c], expect[c], 1e-6);
    }
  }
}

TEST(RenderSphere, SupersampledPixelsAverageTheirFootprint) {
  RenderOptions o;
  o.width = o.height = 64;
  o.circle = {32, 32, 25};
  o.supersamples = 4;
  const Image img = RenderSphere(Plastic(), o);
  const Eigen::Vector3d l = o.light.normalized();
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (int sy = 0; sy < 4; ++sy)
    for (int sx = 0; sx < 4; ++sx)
      mean += ShadeMaterial(Plastic(),
                            *SphereNormalAt(o.circle, 40 + (sx + 0.5) / 4, 27 + (sy + 0.5) / 4),
                            l,
                            {1, 1, 1});
  mean /= 16;
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(img.At(40, 27)[c], mean[c], 1e-6);
}

TEST(RenderSphere, SilhouetteIsAntiAliased) {
  RenderOptions o;
  o.width = o.height = 64;
  o.circle = {32.0, 32.0, 20.25};
  o.background = {1, 1, 1};
  Material black = Plastic();
  black.kd.setZero();
  black.SetScalarKs(0);
  black.ambient.setZero();
  const Image img = RenderSphere(black, o);
  // Row 31 (centre y 31.5) crosses the edge near x = 52.25: pixel 52 is part
  // covered, so neither the sphere's 0 nor the background's 1.
  const float edge = img.At(52, 31)[0];
  EXPECT_GT(edge, 0.05f);
  EXPECT_LT(edge, 0.95f);
  EXPECT_EQ(img.At(63, 31)[0], 1.0f);
  EXPECT_EQ(img.At(32, 31)[0], 0.0f);
  // Coverage adds up to the disc's area within a pixel or so.
  double covered = 0;
  for (int r = 0; r < 64; ++r)
    for (int c = 0; c < 64; ++c) covered += 1.0 - img.At(c, r)[0];
  EXPECT_NEAR(covered, M_PI * 20.25 * 20.25, 2.0);
}

TEST(RenderSphere, NoiseIsSeededAndHasTheRequestedSigma) {
  RenderOptions o;
  o.width = o.height = 128;
  o.noise_sigma = 0.01;
  o.seed = 5;
  const Image a = RenderSphere(Plastic(), o), b = RenderSphere(Plastic(), o);
  EXPECT_EQ(a.rgb, b.rgb);
  RenderOptions clean = o;
  clean.noise_sigma = 0;
  const Image c = RenderSphere(Plastic(), clean);
  double sum2 = 0;
  for (size_t i = 0; i < a.rgb.size(); ++i) sum2 += (a.rgb[i] - c.rgb[i]) * (a.rgb[i] - c.rgb[i]);
  EXPECT_NEAR(std::sqrt(sum2 / a.rgb.size()), 0.01, 5e-4);
}

TEST(RenderSphere, RejectsBadOptions) {
  RenderOptions o;
  o.light = {0, 0, 0};
  EXPECT_THROW(RenderSphere(Plastic(), o), std::invalid_argument);
  o = RenderOptions();
  o.circle.radius_px = -1;
  EXPECT_THROW(RenderSphere(Plastic(), o), std::invalid_argument);
  Material bad = Plastic();
  bad.eta = 0.9;
  EXPECT_THROW(RenderSphere(bad, RenderOptions()), std::invalid_argument);
}

}  // namespace
}  // namespace ctfit
