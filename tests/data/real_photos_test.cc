// Detection on real photographs from ../shared/data (see its README). The
// tests skip, saying why, when that folder is absent.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "ctfit/detect/sphere_detector.h"
#include "ctfit/image/image_io.h"

namespace ctfit {
namespace {

const std::string kData = CTFIT_SHARED_DATA;
// The circle the README derives from DiLiGenT's ground-truth normals.
const Circle kDiligentCircle{308.37, 264.37, 70.75};

double Median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// Mean angle (degrees) between the normals two circles give, over the pixels
// where the reference normal has n_z > 0.2.
double MeanNormalAngleDegrees(const Circle& a, const Circle& reference, int width, int height) {
  double sum = 0;
  int count = 0;
  for (int row = 0; row < height; ++row) {
    for (int col = 0; col < width; ++col) {
      const auto r = SphereNormalAt(reference, col + 0.5, row + 0.5);
      if (!r || r->z() <= 0.2) continue;
      const auto n = SphereNormalAt(a, col + 0.5, row + 0.5);
      const double dot = n ? std::clamp(n->dot(*r), -1.0, 1.0) : r->z();  // outside a: n = rim
      sum += std::acos(dot) * 180.0 / M_PI;
      ++count;
    }
  }
  return sum / count;
}

// The benchmark's normals (normal_gt.exr: R, G, B = n_x, n_y, n_z, zero off
// the sphere) and its mask, or a reason they cannot be used.
struct GroundTruth {
  Image normals, mask;
  std::string missing;
};

GroundTruth ReadDiligentGroundTruth() {
  GroundTruth truth;
  const std::string normals = kData + "/diligent_ball/normal_gt.exr";
  const std::string mask = kData + "/diligent_ball/mask.png";
  if (!std::filesystem::exists(normals) || !std::filesystem::exists(mask)) {
    truth.missing = normals + " or " + mask + " is absent";
    return truth;
  }
  ReadOptions linear;
  linear.colorspace = Colorspace::kLinear;
  truth.normals = ReadImage(normals, linear);
  truth.mask = ReadImage(mask, linear);
  return truth;
}

// Mean angle (degrees) between the normals `circle` implies and the
// benchmark's, over the mask's pixels; outside the circle its normal is the
// rim's, in the pixel's direction.
double MeanAngleToGroundTruthDegrees(const Circle& circle, const GroundTruth& truth) {
  double sum = 0;
  int count = 0;
  for (int row = 0; row < truth.mask.height; ++row) {
    for (int col = 0; col < truth.mask.width; ++col) {
      const float* gt = truth.normals.At(col, row);
      if (truth.mask.At(col, row)[0] <= 0.5f) continue;
      const Eigen::Vector3d reference(gt[0], gt[1], gt[2]);
      if (reference.norm() < 0.5) continue;  // the mask's rim beyond the normals
      const double x = col + 0.5 - circle.cx_px, y = -(row + 0.5 - circle.cy_px);
      const auto n = SphereNormalAt(circle, col + 0.5, row + 0.5);
      const Eigen::Vector3d implied = n ? *n : Eigen::Vector3d(x, y, 0.0);
      sum += AngleBetweenDegrees(implied, reference);
      ++count;
    }
  }
  EXPECT_GT(count, 10000);
  return sum / count;
}

TEST(RealPhotos, DiligentGroundTruthNormalsAreTheReadmesCircles) {
  const GroundTruth truth = ReadDiligentGroundTruth();
  if (!truth.missing.empty()) GTEST_SKIP() << truth.missing;
  const double angle = MeanAngleToGroundTruthDegrees(kDiligentCircle, truth);
  std::printf("DiLiGenT ball: the README's circle is %.3f deg from normal_gt.exr\n", angle);
  EXPECT_LT(angle, 0.1);
}

TEST(RealPhotos, DiligentBallIsFoundInMostImagesAndItsCircleMatches) {
  const std::string dir = kData + "/diligent_ball";
  if (!std::filesystem::exists(dir + "/filenames.txt")) GTEST_SKIP() << dir << " is absent";
  std::ifstream names(dir + "/filenames.txt");
  std::vector<double> cx, cy, r;
  int images = 0;
  std::string name;
  while (names >> name) {
    ++images;
    const auto found = DetectSpheres(ReadImage(dir + "/" + name));
    if (found.empty()) continue;
    cx.push_back(found[0].circle.cx_px);
    cy.push_back(found[0].circle.cy_px);
    r.push_back(found[0].circle.radius_px);
  }
  ASSERT_EQ(images, 24);
  const Circle median{Median(cx), Median(cy), Median(r)};
  std::printf("DiLiGenT ball: found in %zu of %d images; median circle (%.3f, %.3f) r %.3f\n",
              r.size(),
              images,
              median.cx_px,
              median.cy_px,
              median.radius_px);
  // All 24 are found (measured); images lit from below or behind are the
  // hard ones, where the floor's reflection and a dim rim leave little edge.
  EXPECT_GE(r.size(), 23u);
  EXPECT_LE(std::hypot(median.cx_px - kDiligentCircle.cx_px, median.cy_px - kDiligentCircle.cy_px),
            0.5);
  // The photographed silhouette is about 0.45 px wider than the normals'
  // circle (the rim pixels' coverage puts its edges at 237.15 and 379.6 on
  // row 264, against 237.62 and 379.12): the radius is held to 0.6 px.
  EXPECT_LE(std::abs(median.radius_px - kDiligentCircle.radius_px), 0.6);
  const double angle = MeanNormalAngleDegrees(median, kDiligentCircle, 612, 512);
  std::printf(
      "DiLiGenT ball: normals from the detected circle are %.3f deg from the ground truth's "
      "circle\n",
      angle);
  EXPECT_LT(angle, 1.0);
  const GroundTruth truth = ReadDiligentGroundTruth();
  if (!truth.missing.empty()) GTEST_SKIP() << truth.missing;
  const double to_truth = MeanAngleToGroundTruthDegrees(median, truth);
  std::printf("DiLiGenT ball: normals from the detected circle are %.3f deg from normal_gt.exr\n",
              to_truth);
  EXPECT_LE(to_truth, 1.0);
}

TEST(RealPhotos, DiligentMaskGivesTheGroundTruthCircle) {
  const std::string mask = kData + "/diligent_ball/mask.png";
  if (!std::filesystem::exists(mask)) GTEST_SKIP() << mask << " is absent";
  ReadOptions linear;
  linear.colorspace = Colorspace::kLinear;
  const DetectedSphere s = SphereFromMask(ReadImage(mask, linear));
  EXPECT_LE(
      std::hypot(s.circle.cx_px - kDiligentCircle.cx_px, s.circle.cy_px - kDiligentCircle.cy_px),
      0.1);
  EXPECT_LE(std::abs(s.circle.radius_px - kDiligentCircle.radius_px), 0.1);
  EXPECT_LT(MeanNormalAngleDegrees(s.circle, kDiligentCircle, 612, 512), 0.1);
  const GroundTruth truth = ReadDiligentGroundTruth();
  if (!truth.missing.empty()) GTEST_SKIP() << truth.missing;
  const double to_truth = MeanAngleToGroundTruthDegrees(s.circle, truth);
  std::printf("DiLiGenT ball: normals from the mask's circle are %.3f deg from normal_gt.exr\n",
              to_truth);
  EXPECT_LE(to_truth, 1.0);
}

TEST(RealPhotos, UwGreyBallIsFoundInEveryImageConsistentWithItsMask) {
  const std::string dir = kData + "/uw_gray_chrome/gray";
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << dir << " is absent";
  ReadOptions linear;
  linear.colorspace = Colorspace::kLinear;
  const Circle mask = SphereFromMask(ReadImage(dir + "/gray.mask.tga", linear)).circle;
  for (int k = 0; k < 12; ++k) {
    const std::string path = dir + "/gray." + std::to_string(k) + ".tga";
    const auto found = DetectSpheres(ReadImage(path));
    ASSERT_FALSE(found.empty()) << path;
    const Circle& c = found[0].circle;
    // The mask is a drawn disc centred on (245, 145) with radius 108; the
    // photographed silhouette sits about 0.7 px away from it (median of the
    // detections: 245.7, 144.7, r 108.0), and the pedestal touching the ball
    // disturbs some images by a further pixel.
    EXPECT_LE(std::hypot(c.cx_px - mask.cx_px, c.cy_px - mask.cy_px), 2.5) << path;
    EXPECT_LE(std::abs(c.radius_px - mask.radius_px), 1.5) << path;
  }
}

TEST(RealPhotos, UwChromeBallIsFoundWhereItsRimShows) {
  const std::string dir = kData + "/uw_gray_chrome/chrome";
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << dir << " is absent";
  ReadOptions linear;
  linear.colorspace = Colorspace::kLinear;
  const Circle mask = SphereFromMask(ReadImage(dir + "/chrome.mask.tga", linear)).circle;
  int found_ok = 0, found_any = 0;
  std::vector<std::string> missed;
  for (int k = 0; k < 12; ++k) {
    const std::string path = dir + "/chrome." + std::to_string(k) + ".tga";
    const auto found = DetectSpheres(ReadImage(path));
    if (found.empty()) continue;
    ++found_any;
    const double off =
        std::hypot(found[0].circle.cx_px - mask.cx_px, found[0].circle.cy_px - mask.cy_px);
    std::printf("chrome.%d: (%.2f, %.2f) r %.2f, %.2f px from the mask's centre\n",
                k,
                found[0].circle.cx_px,
                found[0].circle.cy_px,
                found[0].circle.radius_px,
                off);
    if (off <= 1.5 && std::abs(found[0].circle.radius_px - mask.radius_px) <= 1.5) ++found_ok;
  }
  // A mirror ball under one light is black but for the highlight: in some
  // images only a sliver of its rim shows against the wall (4 and 5: a 70
  // degree arc beside the highlight's flare; not found). Those are fitted
  // with the circle found in the others (one detection per capture). Image
  // 0's rim is outshone by its reflections on most rays: found by the
  // second, three-edges-per-ray consensus, 1.8 px from the drawn mask (the
  // others' median is itself 1.1 px from it).
  std::printf("UW chrome ball: found in %d of 12 images on its own, %d within 1.5 px of the mask\n",
              found_any,
              found_ok);
  EXPECT_GE(found_any, 10);
  EXPECT_GE(found_ok, 8);
}

}  // namespace
}  // namespace ctfit
