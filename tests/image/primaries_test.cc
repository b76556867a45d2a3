#include "ctfit/image/primaries.h"

#include <gtest/gtest.h>

#include "ctfit/image/color.h"

namespace ctfit {
namespace {

// The Y row of Rec.709's RGB -> XYZ is BT.709's luminance weights, and its
// white is D65's XYZ (0.9505, 1, 1.089).
TEST(Primaries, Rec709ToXyzHasTheStandardsLuminanceRowAndWhite) {
  const Eigen::Matrix3d m = RgbToXyz(kRec709Primaries);
  EXPECT_NEAR(m(1, 0), 0.2126, 1e-4);
  EXPECT_NEAR(m(1, 1), 0.7152, 1e-4);
  EXPECT_NEAR(m(1, 2), 0.0722, 1e-4);
  EXPECT_NEAR(m(1, 0), Rec709Luminance(1.0, 0.0, 0.0), 1e-4);
  const Eigen::Vector3d white = m * Eigen::Vector3d::Ones();
  EXPECT_NEAR(white.x(), 0.9505, 1e-4);
  EXPECT_NEAR(white.y(), 1.0, 1e-12);
  EXPECT_NEAR(white.z(), 1.0891, 1e-4);
}

TEST(Primaries, Rec709ToItselfIsTheIdentity) {
  EXPECT_TRUE(ToRec709(kRec709Primaries).isApprox(Eigen::Matrix3d::Identity(), 1e-12));
}

// ACEScg (AP1, ACES white) to linear Rec.709 with Bradford adaptation, as
// the ACES reference and engines print it (e.g. Unreal's AP1_2_sRGB):
// 1.70505 -0.62179 -0.08326 / -0.13026 1.14080 -0.01055 / -0.02400 -0.12897 1.15297.
TEST(Primaries, Ap1ToRec709MatchesThePublishedBradfordMatrix) {
  Eigen::Matrix3d published;
  published << 1.70505, -0.62179, -0.08326, -0.13026, 1.14080, -0.01055, -0.02400, -0.12897,
      1.15297;
  const Eigen::Matrix3d m = ToRec709(kAp1Primaries);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(m(r, c), published(r, c), 2e-4) << r << "," << c;
  // White stays white: the adaptation maps the ACES white to D65.
  EXPECT_TRUE((m * Eigen::Vector3d::Ones()).isApprox(Eigen::Vector3d::Ones(), 1e-9));
}

TEST(Primaries, BradfordBetweenEqualWhitesIsTheIdentity) {
  const Eigen::Vector2d d65(0.3127, 0.3290);
  EXPECT_TRUE(BradfordAdaptation(d65, d65).isApprox(Eigen::Matrix3d::Identity(), 1e-12));
}

TEST(Primaries, NamesOnlyTheSpacesWhoseNameStatesThePrimaries) {
  ASSERT_TRUE(NamedPrimaries("ACEScg").has_value());
  EXPECT_TRUE(NamedPrimaries("ACEScg")->Near(kAp1Primaries, 0.0));
  EXPECT_TRUE(NamedPrimaries("aces2065-1")->Near(kAp0Primaries, 0.0));
  for (const char* none : {"Linear", "sRGB", "scene_linear", "", "Rec709"})
    EXPECT_FALSE(NamedPrimaries(none).has_value()) << none;
}

TEST(Primaries, RefusesPrimariesThatSpanNoVolume) {
  const Chromaticities collinear{{0.2, 0.3, 0.3, 0.3, 0.4, 0.3, 0.3127, 0.3290}};
  EXPECT_THROW(RgbToXyz(collinear), std::invalid_argument);
  const Chromaticities no_luminance{{0.64, 0.0, 0.30, 0.60, 0.15, 0.06, 0.3127, 0.3290}};
  EXPECT_THROW(RgbToXyz(no_luminance), std::invalid_argument);
  const Chromaticities infinite{{0.64, 0.33, 0.30, 0.60, 0.15, 0.06, 0.3127, HUGE_VAL}};
  EXPECT_THROW(ToRec709(infinite), std::invalid_argument);
}

}  // namespace
}  // namespace ctfit
