// The shading test (sphere_evidence.h): rendered spheres under several
// lights against flat discs painted with what fools a circle finder.
#include "ctfit/detect/sphere_evidence.h"

#include <gtest/gtest.h>

#include <functional>
#include <random>

#include "../support/test_scenes.h"
#include "ctfit/detect/sphere_detector.h"

namespace ctfit {
namespace {

const Circle kCircle{100.3, 95.7, 70.2};

// A disc whose luminance is `value(x, y)` (image coordinates relative to the
// centre, in radii) on a grey backdrop, with Gaussian noise.
Image PaintedDisc(const std::function<double(double, double)>& value, double noise) {
  Image image(200, 190);
  std::mt19937 rng(7);
  std::normal_distribution<double> gauss(0.0, noise);
  for (int row = 0; row < image.height; ++row) {
    for (int col = 0; col < image.width; ++col) {
      const double x = (col + 0.5 - kCircle.cx_px) / kCircle.radius_px;
      const double y = (row + 0.5 - kCircle.cy_px) / kCircle.radius_px;
      const double v = (x * x + y * y < 1 ? value(x, y) : 0.3) + gauss(rng);
      for (int c = 0; c < 3; ++c) image.At(col, row)[c] = float(v);
    }
  }
  return image;
}

TEST(SphereEvidence, RenderedSpheresAreConfidentUnderFrontSideAndBackLight) {
  for (const Eigen::Vector3d& light : {Eigen::Vector3d(0.0, 0.0, 1.0),
                                       Eigen::Vector3d(0.8, 0.3, 0.5),
                                       Eigen::Vector3d(-0.9, 0.35, -0.15)}) {
    RenderOptions o;
    o.width = 200;
    o.height = 190;
    o.circle = kCircle;
    o.light = light;
    o.noise_sigma = 0.01;
    o.background = {0.1, 0.1, 0.1};
    const Image image = RenderSphere(
        testing::MakeMaterial(0.25, 1.5, 0.4, {0.55, 0.35, 0.25}, {0.01, 0.01, 0.01}), o);
    const ShadingEvidence e = SphereShadingEvidence(image, kCircle);
    EXPECT_GT(e.confidence, kDefaultMinConfidence)
        << light.transpose() << " explained " << e.explained << " snr " << e.snr;
  }
}

TEST(SphereEvidence, FlatDiscsAreNotSpheresWhateverTheirPaint) {
  struct Paint {
    const char* name;
    std::function<double(double, double)> value;
  };
  const Paint paints[] = {
      {"uniform", [](double, double) { return 0.6; }},
      {"planar gradient", [](double x, double y) { return 0.5 + 0.2 * x - 0.1 * y; }},
      {"embossed texture",
       [](double x, double y) { return 0.5 + 0.1 * std::sin(23 * x) * std::cos(17 * y); }},
  };
  for (const Paint& p : paints) {
    const ShadingEvidence e = SphereShadingEvidence(PaintedDisc(p.value, 0.01), kCircle);
    EXPECT_LT(e.confidence, 0.2) << p.name << " explained " << e.explained << " snr " << e.snr;
  }
}

TEST(SphereEvidence, IsZeroForACircleOutsideTheImage) {
  const Circle outside{-500, -500, 20};
  EXPECT_EQ(SphereShadingEvidence(PaintedDisc([](double, double) { return 0.5; }, 0.01), outside)
                .confidence,
            0.0);
}

}  // namespace
}  // namespace ctfit
