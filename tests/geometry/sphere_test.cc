#include "ctfit/geometry/sphere.h"

#include <gtest/gtest.h>

#include <stdexcept>

namespace ctfit {
namespace {

TEST(SphereNormal, PointsAtTheCameraAtTheCentre) {
  const Circle c{50.0, 40.0, 20.0};
  const auto n = SphereNormalAt(c, 50.0, 40.0);
  ASSERT_TRUE(n);
  EXPECT_NEAR((*n - Eigen::Vector3d(0, 0, 1)).norm(), 0.0, 1e-15);
}

TEST(SphereNormal, FollowsTheCameraFrameXRightYUp) {
  const Circle c{50.0, 40.0, 20.0};
  // 10 px right of the centre: n_x = 0.5, n_y = 0.
  const auto right = SphereNormalAt(c, 60.0, 40.0);
  EXPECT_NEAR(right->x(), 0.5, 1e-15);
  EXPECT_NEAR(right->z(), std::sqrt(0.75), 1e-15);
  // 10 px *above* (smaller row): n_y = +0.5 since y is up in the camera frame.
  const auto up = SphereNormalAt(c, 50.0, 30.0);
  EXPECT_NEAR(up->y(), 0.5, 1e-15);
  EXPECT_FALSE(SphereNormalAt(c, 70.0, 40.0));  // on the silhouette: rho = 1
}

TEST(SphereNormal, UsesPixelCentresAtHalfIntegers) {
  EXPECT_EQ(PixelCenter(0, 0), Eigen::Vector2d(0.5, 0.5));
  const Circle c{10.5, 10.5, 5.0};
  EXPECT_NEAR(SphereNormalAt(c, PixelCenter(10, 10).x(), PixelCenter(10, 10).y())->z(), 1.0, 1e-15);
}

TEST(SphereNormal, PixelInsideCircleNeedsTheWholeSquareInside) {
  const Circle c{10.0, 10.0, 5.0};
  EXPECT_TRUE(PixelInsideCircle(c, 10, 10));
  EXPECT_FALSE(PixelInsideCircle(c, 14, 9));  // centre at 4.5 px, corner beyond 5
  EXPECT_FALSE(PixelInsideCircle(c, 20, 20));
}

TEST(Circle, RejectsNonPositiveOrNonFiniteRadius) {
  EXPECT_THROW((Circle{0, 0, 0}).Check(), std::invalid_argument);
  EXPECT_THROW((Circle{0, 0, -1}).Check(), std::invalid_argument);
  EXPECT_THROW((Circle{NAN, 0, 1}).Check(), std::invalid_argument);
  EXPECT_NO_THROW((Circle{0, 0, 1}).Check());
}

TEST(Direction, NormalizesAndRejectsZero) {
  EXPECT_NEAR(NormalizedDirection({0, 3, 4}, "light").y(), 0.6, 1e-15);
  EXPECT_THROW(NormalizedDirection({0, 0, 0}, "light"), std::invalid_argument);
  EXPECT_THROW(NormalizedDirection({NAN, 0, 1}, "light"), std::invalid_argument);
}

}  // namespace
}  // namespace ctfit
