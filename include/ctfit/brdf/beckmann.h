#pragma once
// Beckmann microfacet distribution as the lecture and Cook-Torrance write it.
//
// Reference: P. Beckmann and A. Spizzichino 1963; Cook and Torrance 1982, eq. (D);
// Blinn 1977.
//   D(delta) = exp(-(tan(delta) / m)^2) / (m^2 cos^4(delta))
// with delta the angle between the normal n and the half vector h.
//
// Normalization (a convention, recorded in every JSON): there is NO 1/pi factor,
// so D(0) = 1/m^2 and D is not a normalized density (its projected-area integral
// over the hemisphere is pi, not 1). Renderers that use the normalized Beckmann
// D / pi need ks scaled accordingly (docs/conventions.md).

#include <cmath>

namespace ctfit {

// exp(-690) ~ 1e-300; beyond it D is 0 to double precision (times any
// 1/(m^2 cos^4) ctfit reaches, at m >= 0.005).
inline constexpr double kBeckmannMaxExponent = 690.0;

// D as a function of cos(delta) = n.h and the RMS slope m.
//   n_dot_h : cosine of the angle between n and h, in [-1, 1]; values <= 0
//             (h below the surface) give 0.
//   m       : RMS microfacet slope, > 0 (the fitter bounds it to [0.005, 2]).
// tan^2 is computed from cos^2 rather than through acos/tan so that autodiff
// has no singular derivative at delta = 0 (STYLE.md).
template <typename T>
T BeckmannD(const T& n_dot_h, const T& m) {
  using std::exp;
  if (n_dot_h <= T(0.0)) {
    return T(0.0);
  }
  const T cos2 = n_dot_h * n_dot_h;
  const T tan2 = (T(1.0) - cos2) / cos2;
  const T m2 = m * m;
  const T exponent = tan2 / m2;
  // Far from the peak exp(-exponent) is below 1e-300 (0 in double, reached
  // through libm's slow underflow path): return the 0 it would have
  // produced, with a zero derivative.
  if (exponent > T(kBeckmannMaxExponent)) return T(0.0);
  return exp(-exponent) / (m2 * cos2 * cos2);
}

}  // namespace ctfit
