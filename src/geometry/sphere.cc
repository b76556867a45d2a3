// The sphere's circle and the normals it implies at each pixel (sphere.h).
#include "ctfit/geometry/sphere.h"

#include <Eigen/Geometry>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace ctfit {

void Circle::Check() const {
  if (!std::isfinite(cx_px) || !std::isfinite(cy_px) || !std::isfinite(radius_px) ||
      radius_px <= 0.0) {
    std::ostringstream s;
    s << "circle " << cx_px << "," << cy_px << "," << radius_px
      << " is not a circle (expected finite centre and radius > 0 px)";
    throw std::invalid_argument(s.str());
  }
}

double NormalizedRadius(const Circle& circle, double x_px, double y_px) {
  return std::hypot(x_px - circle.cx_px, y_px - circle.cy_px) / circle.radius_px;
}

std::optional<Eigen::Vector3d> SphereNormalAt(const Circle& circle, double x_px, double y_px) {
  const double nx = (x_px - circle.cx_px) / circle.radius_px;
  const double ny = -(y_px - circle.cy_px) / circle.radius_px;
  const double rho2 = nx * nx + ny * ny;
  if (!(rho2 < 1.0)) {
    return std::nullopt;
  }
  return Eigen::Vector3d(nx, ny, std::sqrt(1.0 - rho2));
}

bool PixelInsideCircle(const Circle& circle, int col, int row) {
  const Eigen::Vector2d p = PixelCenter(col, row);
  return NormalizedRadius(circle, p.x(), p.y()) * circle.radius_px + kHalfPixelDiagonal <
         circle.radius_px;
}

Eigen::Vector3d NormalizedDirection(const Eigen::Vector3d& direction, const char* what) {
  const double norm = direction.norm();
  if (!std::isfinite(norm) || norm < 1e-12) {
    std::ostringstream s;
    s << what << " " << direction.x() << "," << direction.y() << "," << direction.z()
      << " is not a direction (expected a finite, non-zero vector)";
    throw std::invalid_argument(s.str());
  }
  return direction / norm;
}

double AngleBetweenDegrees(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  // atan2 of |a x b| and a.b: accurate at small angles, where acos is not.
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / M_PI;
}

}  // namespace ctfit
