#pragma once
// A sphere seen by an orthographic camera, and the surface normal per pixel.
//
// Conventions (docs/conventions.md):
//   - Pixel (col, row) covers [col, col+1) x [row, row+1); its centre is at
//     (col + 0.5, row + 0.5). Image x grows right, y grows down.
//   - A sphere in the image is the circle (cx, cy, r) in those pixel units.
//   - Camera frame: x right, y up, z toward the camera; view v = (0, 0, 1).
//   - The normal at image point (x, y) is
//       n = ((x - cx)/r, -(y - cy)/r, sqrt(1 - rho^2)),  rho^2 = n_x^2 + n_y^2.

#include <Eigen/Core>
#include <optional>

namespace ctfit {

// Direction toward the orthographic camera, the same at every pixel.
inline const Eigen::Vector3d kViewDirection(0.0, 0.0, 1.0);

struct Circle {
  double cx_px = 0.0;
  double cy_px = 0.0;
  double radius_px = 0.0;

  // Throws std::invalid_argument unless all are finite and radius_px > 0.
  void Check() const;
};

// True for the same circle to the bit: observations that share one circle
// (one detection or mask for a whole capture) carry equal values.
inline bool SameCircle(const Circle& a, const Circle& b) {
  return a.cx_px == b.cx_px && a.cy_px == b.cy_px && a.radius_px == b.radius_px;
}

// Whether two circles overlap (centres closer than the sum of the radii):
// in one picture, two spheres that do are one sphere found twice.
inline bool CirclesOverlap(const Circle& a, const Circle& b) {
  const double dx = a.cx_px - b.cx_px, dy = a.cy_px - b.cy_px;
  const double reach = a.radius_px + b.radius_px;
  return dx * dx + dy * dy < reach * reach;
}

// Image position of pixel (col, row)'s centre.
inline Eigen::Vector2d PixelCenter(int col, int row) { return {col + 0.5, row + 0.5}; }

// The normal at image point (x_px, y_px), or nothing outside the circle
// (rho >= 1, where the camera sees no sphere).
std::optional<Eigen::Vector3d> SphereNormalAt(const Circle& circle, double x_px, double y_px);

// rho = |(x, y) - centre| / r, the normalized distance from the centre.
double NormalizedRadius(const Circle& circle, double x_px, double y_px);

// Half the diagonal of a pixel: a pixel whose centre lies more than this from
// the silhouette is wholly inside or wholly outside the sphere.
inline constexpr double kHalfPixelDiagonal = 0.7071067811865476;

// True if the whole square of pixel (col, row) lies inside the circle.
bool PixelInsideCircle(const Circle& circle, int col, int row);

// Unit vector along `direction`; throws std::invalid_argument naming `what`
// if it is not finite or has zero length.
Eigen::Vector3d NormalizedDirection(const Eigen::Vector3d& direction, const char* what);

// The angle between two directions (any length > 0), degrees, in [0, 180].
double AngleBetweenDegrees(const Eigen::Vector3d& a, const Eigen::Vector3d& b);

}  // namespace ctfit
