#pragma once
// sRGB transfer functions (IEC 61966-2-1), per channel, values in [0, 1].

#include <cmath>

namespace ctfit {

// Encoded sRGB value -> linear light.
inline double SrgbToLinear(double encoded) {
  return encoded <= 0.04045 ? encoded / 12.92 : std::pow((encoded + 0.055) / 1.055, 2.4);
}

// Linear light -> encoded sRGB (input clamped to [0, 1]).
inline double LinearToSrgb(double linear) {
  const double x = linear < 0.0 ? 0.0 : (linear > 1.0 ? 1.0 : linear);
  return x <= 0.0031308 ? 12.92 * x : 1.055 * std::pow(x, 1.0 / 2.4) - 0.055;
}

// Luminance of a linear RGB value with the Rec. 709 / sRGB primaries'
// weights (ITU-R BT.709, the Y row of the RGB -> XYZ matrix): relative units.
template <typename T>
inline T Rec709Luminance(T r, T g, T b) {
  return T(0.2126) * r + T(0.7152) * g + T(0.0722) * b;
}
inline float Rec709Luminance(const float* rgb) { return Rec709Luminance(rgb[0], rgb[1], rgb[2]); }

}  // namespace ctfit
