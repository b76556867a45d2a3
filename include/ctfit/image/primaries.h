#pragma once
// RGB primaries and the 3x3 that takes linear RGB in one set of primaries to
// ctfit's working space, linear Rec.709 (sRGB's primaries, D65 white).
//
// RGB -> XYZ from the primaries' and white's CIE xy (SMPTE RP 177-1993,
// section 3.3): the columns are the primaries' XYZ (x/y, 1, (1-x-y)/y),
// each scaled so that RGB (1, 1, 1) maps to the white's XYZ with Y = 1.
// A source with another white is adapted to D65 with the Bradford transform
// (Lam 1985; the von Kries scaling in its cone space), as ACES and
// OpenColorIO's ACES configs do for AP0/AP1 (white near D60) to Rec.709.
// Eigen only: the reader (image_io.cc) applies it to decoded linear pixels.

#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <optional>
#include <string>

namespace ctfit {

// CIE 1931 xy of the red, green and blue primaries and the white, in the
// order of OpenEXR's `chromaticities` attribute.
struct Chromaticities {
  std::array<double, 8> xy;  // Rx Ry Gx Gy Bx By Wx Wy

  // Whether every coordinate is within `tolerance` of `other`'s (headers
  // round xy to 3 or 4 digits).
  bool Near(const Chromaticities& other, double tolerance = 2e-3) const {
    for (int k = 0; k < 8; ++k)
      if (!(std::abs(xy[k] - other.xy[k]) <= tolerance)) return false;
    return true;
  }
};

// ITU-R BT.709 (sRGB's primaries), D65.
constexpr Chromaticities kRec709Primaries{{0.64, 0.33, 0.30, 0.60, 0.15, 0.06, 0.3127, 0.3290}};
// ACES AP1 (ACEScg, ACEScct), white (0.32168, 0.33767) (SMPTE ST 2065-1 / S-2014-004).
constexpr Chromaticities kAp1Primaries{
    {0.713, 0.293, 0.165, 0.830, 0.128, 0.044, 0.32168, 0.33767}};
// ACES AP0 (ACES2065-1), same white.
constexpr Chromaticities kAp0Primaries{
    {0.7347, 0.2653, 0.0, 1.0, 0.0001, -0.0770, 0.32168, 0.33767}};

// The primaries of a colour space known by name ("ACEScg", "ACES2065-1",
// as OpenColorIO's ACES configs and OpenImageIO spell them, case-insensitive),
// or nothing for a name that does not say (sRGB, linear, scene_linear, ...).
std::optional<Chromaticities> NamedPrimaries(const std::string& colour_space);

// Linear RGB in `c`'s primaries -> CIE XYZ (Y = 1 for RGB white). Throws
// std::invalid_argument for primaries that span no volume (collinear, or
// a y of 0).
Eigen::Matrix3d RgbToXyz(const Chromaticities& c);

// The Bradford chromatic adaptation of XYZ from white `from` to white `to`
// (CIE xy each).
Eigen::Matrix3d BradfordAdaptation(const Eigen::Vector2d& from, const Eigen::Vector2d& to);

// Linear RGB in `c`'s primaries -> linear Rec.709, adapted to D65.
Eigen::Matrix3d ToRec709(const Chromaticities& c);

}  // namespace ctfit
