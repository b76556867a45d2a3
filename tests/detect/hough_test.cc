// ctfit's gradient Hough (src/detect/proposals.cc) is OpenCV's HOUGH_GRADIENT
// method with only the strongest centres examined: with no limit, or on
// pictures with fewer centres than the limit, its circles are
// cv::HoughCircles' own.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "../../src/detect/proposals.h"
#include "../support/test_scenes.h"

namespace ctfit {
namespace {

// A render as an 8-bit picture (linear, clipped at 1).
cv::Mat1b EightBit(const Image& image) {
  cv::Mat1b out(image.height, image.width);
  for (int row = 0; row < image.height; ++row)
    for (int col = 0; col < image.width; ++col) {
      const float* p = image.At(col, row);
      const double y = 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2];
      out(row, col) = cv::saturate_cast<uchar>(255.0 * std::min(1.0, y));
    }
  return out;
}

TEST(GradientHough, GivesOpenCvsCirclesBelowItsCentreLimit) {
  int compared = 0;
  for (const double noise : {0.0, 0.01, 0.03}) {
    RenderOptions o;
    o.width = 240;
    o.height = 160;
    o.noise_sigma = noise;
    o.backdrop = Backdrop::kGradient;
    o.circle = {70.3, 80.6, 44.2};
    o.light = {0.3, 0.4, 1.0};
    const Image left = RenderSphere(testing::MakeMaterial(0.3, 1.5, 0.2, {0.6, 0.5, 0.4}), o);
    o.circle = {180.7, 70.2, 31.5};
    o.seed = 5;
    const Image right = RenderSphere(testing::MakeMaterial(0.1, 1.8, 0.5, {0.2, 0.3, 0.5}), o);
    const cv::Mat1b image = EightBit(testing::SideBySide(left, right, 125));
    for (const auto& [lo, hi, votes] : {std::tuple{20, 60, 30}, {10, 80, 20}, {28, 50, 60}}) {
      std::vector<cv::Vec3f> theirs;
      cv::HoughCircles(image, theirs, cv::HOUGH_GRADIENT, 1, lo, 60, votes, lo, hi);
      SCOPED_TRACE(::testing::Message() << "noise " << noise << ", radii " << lo << "-" << hi);
      const auto all = detect_internal::GradientHough(image, lo, hi, lo, votes, 60, 1u << 30);
      ASSERT_EQ(all.size(), theirs.size());
      for (size_t k = 0; k < all.size(); ++k) {
        for (int i = 0; i < 3; ++i) EXPECT_NEAR(all[k][i], theirs[k][i], 1e-4) << k;
        ++compared;
      }
      // The detector's 256 change nothing on the cleaner pictures.
      if (noise <= 0.01) {
        const auto best = detect_internal::GradientHough(image, lo, hi, lo, votes, 60, 256);
        EXPECT_EQ(best.size(), theirs.size());
      }
    }
  }
  EXPECT_GE(compared, 9);  // each picture gave circles to compare
}

}  // namespace
}  // namespace ctfit
