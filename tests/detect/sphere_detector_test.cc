// Detection accuracy on the renderer's anti-aliased spheres: radii 30-1000 px,
// the backgrounds photographs have, lit and partly lit, noise up to 0.02.
#include "ctfit/detect/sphere_detector.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "../../src/detect/radial_refine.h"
#include "../support/test_scenes.h"
#include "ctfit/detect/circle_fit.h"

namespace ctfit {
namespace {

struct Scene {
  double radius;
  Backdrop backdrop;
  Eigen::Vector3d light;
  double noise;
};

Image RenderScene(const Scene& s, std::mt19937& rng, Circle* truth) {
  std::uniform_real_distribution<double> jitter(-0.5, 0.5);
  RenderOptions o;
  const int margin = int(std::max(12.0, 0.3 * s.radius));
  o.width = int(2 * s.radius) + 2 * margin + 17;
  o.height = int(2 * s.radius) + 2 * margin;
  o.circle = {
      margin + s.radius + 3 + jitter(rng), margin + s.radius + jitter(rng), s.radius + jitter(rng)};
  o.light = s.light;
  o.backdrop = s.backdrop;
  o.background = {0.0, 0.0, 0.0};
  o.noise_sigma = s.noise;
  o.seed = rng();
  *truth = o.circle;
  return RenderSphere(testing::MakeMaterial(0.25, 1.5, 0.4, {0.55, 0.35, 0.25}, {0.01, 0.01, 0.01}),
                      o);
}

TEST(CircleFit, RecoversAnExactArcGeometrically) {
  std::vector<Eigen::Vector2d> pts;
  for (int i = 0; i < 60; ++i) {
    const double a = 0.1 + 1.8 * i / 59.0;  // a 100-degree arc
    pts.emplace_back(40.3 + 25.7 * std::cos(a), -12.1 + 25.7 * std::sin(a));
  }
  pts.emplace_back(0.0, 0.0);  // an outlier
  const auto fit = FitCircleRobust(pts);
  ASSERT_TRUE(fit);
  EXPECT_NEAR(fit->circle.cx_px, 40.3, 1e-6);
  EXPECT_NEAR(fit->circle.cy_px, -12.1, 1e-6);
  EXPECT_NEAR(fit->circle.radius_px, 25.7, 1e-6);
  EXPECT_EQ(fit->inliers, 60);
  EXPECT_FALSE(fit->inlier.back());
}

TEST(SphereDetector, IsSubPixelAccurateOverRadiiBackdropsLightsAndNoise) {
  const double radii[] = {30, 55, 100, 240, 500, 1000};
  const Backdrop backdrops[] = {
      Backdrop::kFlat, Backdrop::kGradient, Backdrop::kNoise, Backdrop::kBright, Backdrop::kFloor};
  // Frontal, side, and from behind-left (a lit crescent, most of the disc in shadow).
  const Eigen::Vector3d lights[] = {{0.0, 0.0, 1.0}, {0.8, 0.3, 0.5}, {-0.9, 0.35, -0.15}};
  const double noises[] = {0.0, 0.01, 0.02};
  std::mt19937 rng(2024);
  std::vector<double> centre_errors, radius_errors;
  int k = 0;
  for (double r : radii) {
    const int per_radius = r >= 500 ? 4 : 8;
    for (int j = 0; j < per_radius; ++j, ++k) {
      const Scene s{r, backdrops[k % 5], lights[(k / 5 + j) % 3], noises[(k + j) % 3]};
      Circle truth;
      const Image img = RenderScene(s, rng, &truth);
      // The circle's accuracy, whatever the confidence: a noise-free lit
      // crescent (light from behind) scores below the default threshold,
      // which the confidence tests hold (sphere_evidence_test.cc,
      // ordinary_photos_test.cc).
      DetectOptions any;
      any.min_confidence = 0.0;
      const auto found = DetectSpheres(img, any);
      if (found.empty())
        WriteImage(testing::TempPath("undetected" + std::to_string(k) + ".exr"), img);
      EXPECT_FALSE(found.empty()) << "r " << r << " backdrop " << BackdropName(s.backdrop)
                                  << " light " << s.light.transpose() << " noise " << s.noise;
      if (found.empty()) continue;
      const Circle& c = found.front().circle;
      const double ec = std::hypot(c.cx_px - truth.cx_px, c.cy_px - truth.cy_px);
      const double er = std::abs(c.radius_px - truth.radius_px);
      centre_errors.push_back(ec);
      radius_errors.push_back(er);
      EXPECT_LE(ec, 0.3) << "centre, r " << r << " " << BackdropName(s.backdrop) << " light "
                         << s.light.transpose() << " noise " << s.noise;
      EXPECT_LE(er, 0.3) << "radius, r " << r << " " << BackdropName(s.backdrop) << " light "
                         << s.light.transpose() << " noise " << s.noise;
      EXPECT_EQ(found.size(), 1u) << "r " << r << " " << BackdropName(s.backdrop);
    }
  }
  auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  std::printf(
      "detection over %zu scenes: centre error median %.4f max %.4f px; radius error median %.4f "
      "max %.4f px\n",
      centre_errors.size(),
      median(centre_errors),
      *std::max_element(centre_errors.begin(), centre_errors.end()),
      median(radius_errors),
      *std::max_element(radius_errors.begin(), radius_errors.end()));
  EXPECT_LE(median(centre_errors), 0.1);
  EXPECT_LE(median(radius_errors), 0.1);
}

}  // namespace
}  // namespace ctfit

namespace ctfit {
namespace {

// Two spheres in one picture (a grey ball beside a darker glossy one), made
// by pasting two renders on the same backdrop side by side.
TEST(SphereDetector, FindsEverySphereInAComposite) {
  for (Backdrop backdrop : {Backdrop::kFlat, Backdrop::kGradient}) {
    RenderOptions a;
    a.width = 720;
    a.height = 360;
    a.backdrop = backdrop;
    a.background = {0.02, 0.02, 0.02};
    a.circle = {180.3, 175.6, 120.2};
    a.light = {0.4, 0.5, 1.0};
    a.noise_sigma = 0.005;
    RenderOptions b = a;
    b.circle = {530.7, 190.2, 95.4};
    b.seed = 9;
    const Image left = RenderSphere(testing::MakeMaterial(0.6, 1.5, 0.05, {0.5, 0.5, 0.5}), a);
    const Image right = RenderSphere(testing::MakeMaterial(0.05, 2.0, 0.8, {0.05, 0.05, 0.06}), b);
    const auto found = DetectSpheres(testing::SideBySide(left, right, 360));
    ASSERT_EQ(found.size(), 2u) << BackdropName(backdrop);
    for (const Circle& truth : {a.circle, b.circle}) {
      const auto match = std::find_if(found.begin(), found.end(), [&](const DetectedSphere& s) {
        return std::hypot(s.circle.cx_px - truth.cx_px, s.circle.cy_px - truth.cy_px) < 0.3 &&
               std::abs(s.circle.radius_px - truth.radius_px) < 0.3;
      });
      EXPECT_NE(match, found.end())
          << "sphere at " << truth.cx_px << "," << truth.cy_px << " on " << BackdropName(backdrop);
    }
  }
}

// A grey ball beside a darker sphere lit from the side on a black backdrop
// (a --reference capture): the terminator hides part of the second one's rim,
// which raises its circle's residual past the further spheres' limit, but its
// shading leaves no doubt.
TEST(SphereDetector, FindsASideLitSphereBesideAGreyBall) {
  RenderOptions o = testing::SideLitPairScene();
  const Image left = RenderSphere(testing::MakeMaterial(0.25, 1.5, 0.05, {0.36, 0.18, 0.066}), o);
  o.circle = testing::kSideLitBallCircle;
  o.seed = 2;
  const Image right = RenderSphere(testing::MakeMaterial(0.3, 1.5, 0.0, {0.1, 0.086, 0.063}), o);
  const auto found = DetectSpheres(testing::SideBySide(left, right, 120));
  ASSERT_EQ(found.size(), 2u);
  for (const Circle& truth : {testing::SideLitPairScene().circle, testing::kSideLitBallCircle}) {
    EXPECT_TRUE(std::any_of(found.begin(),
                            found.end(),
                            [&](const DetectedSphere& s) {
                              return std::hypot(s.circle.cx_px - truth.cx_px,
                                                s.circle.cy_px - truth.cy_px) < 2.0;
                            }))
        << "sphere at " << truth.cx_px;
  }
}

TEST(SphereDetector, FindsNothingInAnImageWithoutASphere) {
  RenderOptions o;
  o.width = 300;
  o.height = 200;
  o.backdrop = Backdrop::kGradient;
  o.circle = {-1000, -1000, 10};  // off the picture
  o.noise_sigma = 0.01;
  EXPECT_TRUE(DetectSpheres(RenderSphere(testing::MakeMaterial(0.3, 1.5, 0.3, {0.5, 0.5, 0.5}), o))
                  .empty());
}

TEST(SphereDetector, MaskGivesItsDiscToSubPixelAccuracy) {
  // A mask marking the pixels whose centres lie inside a known circle.
  const Circle truth{60.37, 55.81, 40.26};
  Image mask(128, 120);
  for (int row = 0; row < mask.height; ++row)
    for (int col = 0; col < mask.width; ++col)
      if (NormalizedRadius(truth, col + 0.5, row + 0.5) < 1.0)
        for (int c = 0; c < 3; ++c) mask.At(col, row)[c] = 1.0f;
  const DetectedSphere s = SphereFromMask(mask);
  EXPECT_NEAR(s.circle.cx_px, truth.cx_px, 0.05);
  EXPECT_NEAR(s.circle.cy_px, truth.cy_px, 0.05);
  EXPECT_NEAR(s.circle.radius_px, truth.radius_px, 0.1);
  Image empty(64, 64);
  EXPECT_THROW(SphereFromMask(empty), std::runtime_error);
}

}  // namespace
}  // namespace ctfit

namespace ctfit {
namespace {

// No ambient light on a black backdrop: the unlit side has no edge at all,
// and in log luminance the terminator (where shading rises from 0) looks like
// one. It must not drag the circle (it did before the RANSAC start).
TEST(SphereDetector, TerminatorOfAnUnlitSideDoesNotDragTheCircle) {
  for (const Eigen::Vector3d& light :
       {Eigen::Vector3d(0.3, 0.4, 1.0), Eigen::Vector3d(-0.8, 0.2, 0.5)}) {
    RenderOptions o;
    o.width = o.height = 128;
    o.circle = {64.0, 64.0, 51.2};
    o.light = light;
    const auto found = DetectSpheres(
        RenderSphere(testing::MakeMaterial(0.3, 1.5, 0.3, {0.5, 0.5, 0.5}, {0, 0, 0}), o));
    ASSERT_FALSE(found.empty()) << light.transpose();
    EXPECT_LT(std::hypot(found[0].circle.cx_px - 64.0, found[0].circle.cy_px - 64.0), 0.15)
        << light.transpose();
    EXPECT_LT(std::abs(found[0].circle.radius_px - 51.2), 0.15) << light.transpose();
  }
}

// Two spheres that touch (a grey reference ball set against the measured
// one) are two, not one found twice: whatever a tenth of a pixel of edge
// noise does to their circles, on a black and on a grey backdrop.
TEST(SphereDetector, TouchingSpheresAreBothReported) {
  for (const double backdrop : {0.0, 0.2}) {
    for (int k = 0; k < 10; ++k) {
      const double shift = 0.1 * k;
      RenderOptions o;
      o.width = 200;
      o.height = 110;
      o.light = {0.3, 0.3, 0.9};
      o.noise_sigma = 0.003;
      o.background = {backdrop, backdrop, backdrop};
      o.seed = uint32_t(1 + k);
      o.circle = {55.3 + 0.37 * shift, 55.2, 40.0};
      const Image left = RenderSphere(testing::MakeMaterial(0.25, 1.5, 0.1, {0.5, 0.4, 0.3}), o);
      o.circle = {55.3 + 0.37 * shift + 80, 55.2 + shift, 40.0};
      o.seed = uint32_t(100 + k);
      const Image right = RenderSphere(testing::MakeMaterial(0.3, 1.5, 0.0, {0.18, 0.18, 0.18}), o);
      const auto found =
          DetectSpheres(testing::SideBySide(left, right, int(55.3 + 0.37 * shift + 40)));
      EXPECT_EQ(found.size(), 2u) << "backdrop " << backdrop << " shift " << shift;
    }
  }
}

// A plastic sphere (m 0.25, kd (0.5, 0.4, 0.3)) lit from near the view on a
// flat backdrop, its circle jittered by up to half a pixel (three draws of
// rng: x, y, radius).
struct NearViewScene {
  double radius, lz, azimuth_deg, noise, backdrop, ambient;
};

struct CircleTally {
  int coordinates = 0, within_two = 0;
  double worst = 0.0;
};

// Exactly one sphere found, each coordinate within 0.25 px and 3 of its
// sigmas of the truth; the tally counts those within 2 sigmas.
void CheckNearViewCircle(const NearViewScene& s,
                         uint32_t seed,
                         std::mt19937& rng,
                         CircleTally* tally) {
  std::uniform_real_distribution<double> jitter(-0.5, 0.5);
  RenderOptions o;
  o.width = o.height = int(2 * s.radius + 40);
  o.circle = {o.width / 2.0 + jitter(rng), o.height / 2.0 + jitter(rng), s.radius + jitter(rng)};
  const double a = s.azimuth_deg * M_PI / 180, sine = std::sqrt(1 - s.lz * s.lz);
  o.light = {sine * std::cos(a), sine * std::sin(a), s.lz};
  o.background = {s.backdrop, s.backdrop, s.backdrop};
  o.noise_sigma = s.noise;
  o.seed = seed;
  const Eigen::Vector3d ambient = Eigen::Vector3d::Constant(s.ambient);
  const auto found = DetectSpheres(
      RenderSphere(testing::MakeMaterial(0.25, 1.5, 0.1, {0.5, 0.4, 0.3}, ambient), o));
  const std::string what = "backdrop " + std::to_string(s.backdrop) + " ambient " +
                           std::to_string(s.ambient) + " r " + std::to_string(s.radius) + " lz " +
                           std::to_string(s.lz) + " azimuth " + std::to_string(s.azimuth_deg) +
                           " noise " + std::to_string(s.noise);
  ASSERT_EQ(found.size(), 1u) << what;
  const DetectedSphere& f = found.front();
  const double error[3] = {f.circle.cx_px - o.circle.cx_px,
                           f.circle.cy_px - o.circle.cy_px,
                           f.circle.radius_px - o.circle.radius_px};
  for (int k = 0; k < 3; ++k) {
    const double sigma = std::sqrt(f.circle_covariance(k, k));
    EXPECT_LE(std::abs(error[k]), 0.25) << what << " coordinate " << k;
    EXPECT_LE(std::abs(error[k]), 3 * sigma) << what << " coordinate " << k;
    tally->worst = std::max(tally->worst, std::abs(error[k]));
    ++tally->coordinates;
    tally->within_two += std::abs(error[k]) <= 2 * sigma;
  }
}

// Prints the tally as `what` and asks `share` of its coordinates within 2
// sigma.
void ExpectWithinTwoSigma(const char* what, const CircleTally& tally, double share) {
  std::printf("%s: worst %.3f px, %d of %d coordinates within 2 sigma\n",
              what,
              tally.worst,
              tally.within_two,
              tally.coordinates);
  EXPECT_GE(tally.within_two, share * tally.coordinates) << what;
}

// Light a little off the view, no ambient, a black backdrop: the unlit
// side's rim shows no edge, and the terminator runs 1-20 px inside it, so
// close that a circle through both fits them about as well as the rim
// alone (it was found up to 2.4 px off, 12 of its sigmas). Over radii,
// elevations and azimuths, every sphere must be found (with noise, the
// half-dark ones were not: a ring of noise edges around them outranked them
// on the working copy), its circle within 0.25 px and 3 sigmas of the
// truth, and 90% of the coordinates within 2 sigmas.
TEST(SphereDetector, TerminatorNearTheRimDoesNotBiasTheCircle) {
  std::mt19937 rng(31);
  CircleTally tally;
  uint32_t scene = 0;
  for (const double r : {48.0, 100.0})
    for (const double lz : {0.97, 0.9, 0.8})
      for (const double azimuth_deg : {0.0, 100.0, 200.0, 300.0})
        for (const double noise : {0.0, 0.004}) {
          CheckNearViewCircle({r, lz, azimuth_deg, noise, 0.0, 0.0}, ++scene, rng, &tally);
          if (HasFatalFailure()) return;
        }
  ExpectWithinTwoSigma("side-lit circles", tally, 0.9);
}

// The same light near the view on backdrops brighter than the sphere's unlit
// side: dim (0.03) without ambient light, where the unlit rim is a step up
// from black, and with ambient 0.01; grey (0.3) with ambient 0.01, where the
// lit rim is darker than the backdrop too. The strongest edge on a ray is
// then often the shading's fall into the unlit band or to the backdrop's
// level, not the rim (circles were up to 1.1 px off, 10 sigma).
TEST(SphereDetector, AnUnlitRimOnABrighterBackdropDoesNotBiasTheCircle) {
  std::mt19937 rng(43);
  CircleTally tally;
  uint32_t scene = 0;
  for (const auto& [backdrop, ambient] :
       {std::pair{0.03, 0.0}, std::pair{0.03, 0.01}, std::pair{0.3, 0.01}})
    for (const double r : {48.0, 100.0})
      for (const double lz : {0.97, 0.9})
        for (const double azimuth_deg : {10.0, 100.0, 190.0, 280.0})
          for (const double noise : {0.0, 0.004}) {
            CheckNearViewCircle(
                {r, lz, azimuth_deg, noise, backdrop, ambient}, ++scene, rng, &tally);
            if (HasFatalFailure()) return;
          }
  ExpectWithinTwoSigma("unlit rims on brighter backdrops", tally, 0.95);
}

// A small sphere (r 20) on black without ambient light, lit from near the
// view: the unlit crescent is at most r (1 - l_z) wide (0.6 px at l_z 0.97,
// 2 px at 0.9) and shows nothing, but a circle a few tenths of a pixel off
// extrapolates an unlit level 2-3% of the shading's amplitude above the
// backdrop, takes the unlit rims for a step, and places them on the
// terminator (circles were up to 0.38 px off, 3.6 sigma; 93% of coordinates
// within 2 sigma). With ambient light, or on a dim backdrop, the crescent is
// a real step, and the check that catches the first case must keep it.
TEST(SphereDetector, ASmallSphereOnBlackIsNotPulledToItsTerminator) {
  std::mt19937 rng(47);
  CircleTally tally;
  uint32_t scene = 100;
  for (const auto& [backdrop, ambient] :
       {std::pair{0.0, 0.0}, std::pair{0.0, 0.01}, std::pair{0.03, 0.0}})
    for (const double lz : {0.97, 0.9})
      for (const double azimuth_deg : {10.0, 55.0, 100.0, 145.0, 190.0, 235.0, 280.0, 325.0})
        for (const double noise : {0.0, 0.004}) {
          CheckNearViewCircle(
              {20.0, lz, azimuth_deg, noise, backdrop, ambient}, ++scene, rng, &tally);
          if (HasFatalFailure()) return;
        }
  ExpectWithinTwoSigma("small spheres", tally, 0.95);
}

// Hand-worked: a circle of radius 10 at the origin, the light (0.6, 0, 0.8)
// toward the right. The ray to the left has n.l = -0.6 rho + 0.8 sqrt(1 -
// rho^2), zero at rho = 0.8: the terminator 2 px inside the rim.
TEST(Terminator, LiesWhereTheShadingOnTheRayMeetsZero) {
  using detect_internal::OnTerminator;
  const Circle c{0.0, 0.0, 10.0};
  const Eigen::Vector3d light(0.6, 0.0, 0.8);
  EXPECT_TRUE(OnTerminator(c, light, {-8.0, 0.0}));   // at the terminator
  EXPECT_TRUE(OnTerminator(c, light, {-8.9, 0.0}));   // nearer it than the rim
  EXPECT_FALSE(OnTerminator(c, light, {-9.1, 0.0}));  // nearer the rim
  EXPECT_FALSE(OnTerminator(c, light, {8.0, 0.0}));   // the lit side has no terminator
  EXPECT_FALSE(OnTerminator(c, light, {0.0, -8.0}));  // across the light: at the rim
  // Image y runs down, camera y up: a light toward the top of the picture
  // leaves the bottom unlit.
  const Eigen::Vector3d up(0.0, 0.6, 0.8);
  EXPECT_TRUE(OnTerminator(c, up, {0.0, 8.0}));
  EXPECT_FALSE(OnTerminator(c, up, {0.0, -8.0}));
  // A terminator closer to the rim than kTerminatorMinGapPx is not told
  // from it: l_z = 0.995 puts it 0.05 px inside.
  const Eigen::Vector3d frontal = Eigen::Vector3d(0.1, 0.0, 0.995).normalized();
  EXPECT_FALSE(OnTerminator(c, frontal, {-9.9, 0.0}));
}

// A glossy dark sphere lit at 45 degrees through an 8-bit file: small
// circles through part of its shading can pass the shading test about as
// well as the sphere (confidence 0.50 against its 0.46). Overlapping it,
// they must not be reported, nor outrank it.
TEST(SphereDetector, ACircleOnASpheresShadingDoesNotOutrankIt) {
  const Material glossy =
      testing::MakeMaterial(0.12, 2.5, 0.05, {0.15, 0.15, 0.1}, {0.05, 0.05, 0.05});
  for (int trial = 0; trial < 50; ++trial) {
    RenderOptions o;
    o.width = o.height = 128;
    o.circle = {64.3 + 0.37 * (trial % 5), 63.6 - 0.29 * (trial % 7), 50.0 + 0.13 * (trial % 3)};
    o.light = {0.6, 0.35, 0.72};
    o.noise_sigma = 0.01;
    o.seed = uint32_t(7000 + trial);
    const Observation obs =
        testing::RenderThroughFile(glossy, o, testing::TempPath("glossy_rank.png"));
    const auto found = DetectSpheres(*obs.image);
    ASSERT_EQ(found.size(), 1u) << "trial " << trial;
    EXPECT_LT(
        std::hypot(found[0].circle.cx_px - o.circle.cx_px, found[0].circle.cy_px - o.circle.cy_px),
        0.2)
        << "trial " << trial;
  }
}

}  // namespace
}  // namespace ctfit
