// Primaries to the working space's 3x3 (primaries.h).
#include "ctfit/image/primaries.h"

#include <algorithm>
#include <cctype>
#include <stdexcept>

namespace ctfit {
namespace {

// XYZ of chromaticity (x, y) at Y = 1.
Eigen::Vector3d XyzOf(double x, double y) {
  if (!(y > 0) || !std::isfinite(x) || !std::isfinite(y)) {
    throw std::invalid_argument("chromaticity (" + std::to_string(x) + ", " + std::to_string(y) +
                                ") has no luminance: y must be positive");
  }
  return {x / y, 1.0, (1.0 - x - y) / y};
}

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

}  // namespace

std::optional<Chromaticities> NamedPrimaries(const std::string& colour_space) {
  const std::string name = Lower(colour_space);
  // The names OpenColorIO's ACES configs (1.x and 2.x) give these spaces.
  for (const char* ap1 : {"acescg", "aces - acescg", "acescct", "aces - acescct", "lin_ap1"})
    if (name == ap1) return kAp1Primaries;
  for (const char* ap0 : {"aces2065-1", "aces - aces2065-1", "aces", "lin_ap0"})
    if (name == ap0) return kAp0Primaries;
  return std::nullopt;
}

Eigen::Matrix3d RgbToXyz(const Chromaticities& c) {
  Eigen::Matrix3d primaries;
  for (int k = 0; k < 3; ++k) primaries.col(k) = XyzOf(c.xy[2 * k], c.xy[2 * k + 1]);
  const Eigen::Vector3d white = XyzOf(c.xy[6], c.xy[7]);
  const Eigen::FullPivLU<Eigen::Matrix3d> lu(primaries);
  if (!lu.isInvertible())
    throw std::invalid_argument("the primaries are collinear: they span no colour volume");
  const Eigen::Vector3d scale = lu.solve(white);
  return primaries * scale.asDiagonal();
}

Eigen::Matrix3d BradfordAdaptation(const Eigen::Vector2d& from, const Eigen::Vector2d& to) {
  // Lam's cone response matrix, as Lindbloom and ACES print it.
  Eigen::Matrix3d cone;
  cone << 0.8951, 0.2664, -0.1614, -0.7502, 1.7135, 0.0367, 0.0389, -0.0685, 1.0296;
  const Eigen::Vector3d source = cone * XyzOf(from.x(), from.y());
  const Eigen::Vector3d target = cone * XyzOf(to.x(), to.y());
  return cone.inverse() * target.cwiseQuotient(source).asDiagonal() * cone;
}

Eigen::Matrix3d ToRec709(const Chromaticities& c) {
  const Eigen::Vector2d white(c.xy[6], c.xy[7]);
  const Eigen::Vector2d d65(kRec709Primaries.xy[6], kRec709Primaries.xy[7]);
  const Eigen::Matrix3d m =
      RgbToXyz(kRec709Primaries).inverse() * BradfordAdaptation(white, d65) * RgbToXyz(c);
  // A header can state anything: infinite or huge coordinates pass the
  // checks above and still give no usable matrix.
  if (!m.allFinite()) throw std::invalid_argument("the chromaticities give no finite conversion");
  return m;
}

}  // namespace ctfit
