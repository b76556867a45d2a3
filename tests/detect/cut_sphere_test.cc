// Spheres cut by the picture's border on their lit side.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>

#include "../support/test_scenes.h"
#include "ctfit/detect/sphere_detector.h"
#include "ctfit/render/render_sphere.h"

namespace ctfit {
namespace {

// A sphere of r 60 in a 320 x 240 picture, lit from l_z toward the border it
// is cut by (`cut`: the share of its diameter beyond the border; side 0-3:
// right, left, bottom, top), on black, with the ambient light given.
struct CutScene {
  RenderOptions options;
  double ambient = 0.0;
  std::string what;
};
CutScene CutSphere(double lz, double cut, int side, double ambient, uint32_t seed) {
  CutScene s;
  RenderOptions& o = s.options;
  o.width = 320;
  o.height = 240;
  const double r = 60, inside = r - cut * 2 * r;  // the centre's distance inside the border
  const double dx[4] = {1, -1, 0, 0}, dy[4] = {0, 0, 1, -1};
  double cx = 160, cy = 120;
  if (side == 0) cx = o.width - inside;
  if (side == 1) cx = inside;
  if (side == 2) cy = o.height - inside;
  if (side == 3) cy = inside;
  o.circle = {cx + 0.3, cy - 0.2, r + 0.1};
  const double sine = std::sqrt(1 - lz * lz);
  o.light = {sine * dx[side], -sine * dy[side], lz};  // image y runs down, camera y up
  o.background = {0.0, 0.0, 0.0};
  o.noise_sigma = 0.004;
  o.seed = seed;
  s.ambient = ambient;
  s.what = "l_z " + std::to_string(lz) + " cut " + std::to_string(cut) + " side " +
           std::to_string(side) + " ambient " + std::to_string(ambient);
  return s;
}

Image Render(const CutScene& s) {
  return RenderSphere(
      testing::MakeMaterial(0.25, 1.5, 0.1, {0.5, 0.4, 0.3}, Eigen::Vector3d::Constant(s.ambient)),
      s.options);
}

bool Near(const Circle& a, const Circle& b) {
  return std::hypot(a.cx_px - b.cx_px, a.cy_px - b.cy_px) < 3 &&
         std::abs(a.radius_px - b.radius_px) < 3;
}

// Without ambient light the unlit side shows nothing, and the border hides
// most of the lit rim: what shows is a lune bounded by a short arc of the rim
// and by the terminator. A smaller circle through both was reported (10 of
// these 36 renders, confidence 0.72-0.86, 5-28 px off). Such a sphere may be
// missed, but nothing else may be reported in its place; the 5 found (where
// the border cuts least or the light is nearest the view) must stay found.
TEST(CutSphere, OnBlackWithoutAmbientNoSmallerCircleIsReported) {
  uint32_t seed = 0;
  int found = 0;
  for (const double lz : {0.5, 0.7, 0.9})
    for (const double cut : {0.1, 0.25, 0.4})
      for (int side = 0; side < 4; ++side) {
        const CutScene s = CutSphere(lz, cut, side, 0.0, ++seed);
        for (const DetectedSphere& d : DetectSpheres(Render(s))) {
          EXPECT_TRUE(Near(d.circle, s.options.circle))
              << s.what << ": reported (" << d.circle.cx_px << ", " << d.circle.cy_px << ") r "
              << d.circle.radius_px;
          found += Near(d.circle, s.options.circle);
        }
      }
  std::printf("cut spheres on black without ambient light: %d of 36 found\n", found);
  EXPECT_GE(found, 5);
}

// With ambient light the unlit rim shows, and the same cut spheres are found.
TEST(CutSphere, WithAmbientLightIsFound) {
  uint32_t seed = 100;
  for (const double lz : {0.5, 0.7, 0.9})
    for (const double cut : {0.1, 0.25, 0.4})
      for (int side = 0; side < 4; ++side) {
        const CutScene s = CutSphere(lz, cut, side, 0.01, ++seed);
        const auto found = DetectSpheres(Render(s));
        ASSERT_FALSE(found.empty()) << s.what;
        EXPECT_TRUE(Near(found.front().circle, s.options.circle)) << s.what;
      }
}

}  // namespace
}  // namespace ctfit
