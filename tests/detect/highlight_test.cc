#include "ctfit/detect/highlight.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "../support/test_scenes.h"
#include "ctfit/detect/sphere_detector.h"
#include "ctfit/util/vectors_file.h"

namespace ctfit {
namespace {

TEST(Highlight, MirrorBallGivesTheLightDirection) {
  for (const Eigen::Vector3d& light : {Eigen::Vector3d(0.3, 0.4, 1.0),
                                       Eigen::Vector3d(-0.6, 0.1, 0.8),
                                       Eigen::Vector3d(0.0, 0.0, 1.0),
                                       Eigen::Vector3d(0.2, -0.7, 0.6)}) {
    RenderOptions o;
    o.width = o.height = 300;
    o.circle = {150.4, 149.7, 120.3};
    o.light = light;
    // Nearly a mirror: a sharp, bright highlight where n = h.
    const Image img =
        RenderSphere(testing::MakeMaterial(0.02, 1.5, 1.0, {0.02, 0.02, 0.02}, {0, 0, 0}), o);
    const auto h = FindHighlight(img, o.circle);
    ASSERT_TRUE(h);
    const Eigen::Vector3d l = MirrorLightDirection(o.circle, h->centroid_px);
    const double angle = std::acos(std::clamp(l.dot(light.normalized()), -1.0, 1.0)) * 180 / M_PI;
    EXPECT_LT(angle, 0.5) << light.transpose();
  }
}

TEST(Highlight, ReflectionLawAtKnownNormals) {
  const Circle c{0, 0, 1};
  // n = v: the light is behind the camera.
  EXPECT_NEAR((MirrorLightDirection(c, {0, 0}) - Eigen::Vector3d(0, 0, 1)).norm(), 0, 1e-12);
  // n at 45 degrees to the right: l = (1, 0, 0), grazing from the right.
  const double s = std::sqrt(0.5);
  EXPECT_NEAR((MirrorLightDirection(c, {s, 0}) - Eigen::Vector3d(1, 0, 0)).norm(), 0, 1e-12);
}

TEST(Highlight, DarkDiscHasNone) {
  Image dark(64, 64);
  EXPECT_FALSE(FindHighlight(dark, {32, 32, 20}));
}

TEST(Highlight, UwChromeBallAgreesWithItsLightsFile) {
  const std::string dir = std::string(CTFIT_SHARED_DATA) + "/uw_gray_chrome";
  if (!std::filesystem::exists(dir + "/lights.txt")) GTEST_SKIP() << dir << " is absent";
  const auto reference = ReadVectorsFile(dir + "/lights.txt");
  ReadOptions linear;
  linear.colorspace = Colorspace::kLinear;
  const Circle circle = SphereFromMask(ReadImage(dir + "/chrome/chrome.mask.tga", linear)).circle;
  std::vector<double> angles;
  for (int k = 0; k < 12; ++k) {
    const auto h =
        FindHighlight(ReadImage(dir + "/chrome/chrome." + std::to_string(k) + ".tga"), circle);
    ASSERT_TRUE(h) << k;
    const Eigen::Vector3d l = MirrorLightDirection(circle, h->centroid_px);
    angles.push_back(std::acos(std::clamp(l.dot(reference[k].normalized()), -1.0, 1.0)) * 180 /
                     M_PI);
  }
  std::sort(angles.begin(), angles.end());
  std::printf("UW chrome lights: median %.2f deg, max %.2f deg from lights.txt\n",
              angles[6],
              angles.back());
  // lights.txt was made from the same highlights by another program; two of
  // its rows sit 5-8 degrees from the saturated cores' centroids.
  EXPECT_LT(angles[6], 3.0);
  EXPECT_LT(angles[9], 5.0);
}

}  // namespace
}  // namespace ctfit
