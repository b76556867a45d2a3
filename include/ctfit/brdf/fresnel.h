#pragma once
// Exact unpolarized Fresnel reflectance of a dielectric.
//
// Reference: R. L. Cook and K. E. Torrance, "A Reflectance Model for Computer
// Graphics", ACM TOG 1(1), 1982, eq. (F); the lecture's form of it:
//   g^2 = eta^2 + c^2 - 1
//   F   = 1/2 (g - c)^2 / (g + c)^2 * [1 + ((c (g + c) - 1) / (c (g - c) + 1))^2]
// It equals the mean of the s- and p-polarized reflectances of the standard
// Fresnel equations (tested in tests/brdf/fresnel_test.cc).
//
// Which angle c is the cosine of is a modelling choice (see FresnelAngle in
// cook_torrance.h): the lecture takes c = n.l, Cook-Torrance 1982 takes v.h.

#include <cmath>

namespace ctfit {

// Smallest cosine the Fresnel term is evaluated at. At c -> 0 the formula tends
// to 1 and stays finite, but c = 0 exactly makes the second ratio 0/1 - fine -
// while a negative c is outside the domain; clamping keeps Jets finite too.
inline constexpr double kFresnelMinCosine = 1e-6;

// Fresnel reflectance F(cos_theta, eta), unitless in [0, 1].
//   cos_theta : cosine of the angle of incidence, clamped to
//               [kFresnelMinCosine, 1]; the clamped value is c above.
//   eta       : relative index of refraction n_inside / n_outside, > 1 for
//               the model's dielectrics (the fitter bounds it to [1.01, 100]).
// Degenerate input: if g^2 <= 0 (only possible for eta < 1, total internal
// reflection) the reflectance is 1.
template <typename T>
T FresnelDielectric(const T& cos_theta, const T& eta) {
  using std::fmax;
  using std::fmin;
  using std::sqrt;
  const T c = fmin(fmax(cos_theta, T(kFresnelMinCosine)), T(1.0));
  const T g2 = eta * eta + c * c - T(1.0);
  if (g2 <= T(0.0)) {
    return T(1.0);
  }
  const T g = sqrt(g2);
  const T g_minus_c = g - c;
  const T g_plus_c = g + c;
  const T a = g_minus_c / g_plus_c;
  // c (g - c) + 1 >= 1 - c^2 >= 0, and equals 0 only at c = 1, g = 0, which
  // g^2 = eta^2 > 0 excludes; the division is safe.
  const T b = (c * g_plus_c - T(1.0)) / (c * g_minus_c + T(1.0));
  return T(0.5) * a * a * (T(1.0) + b * b);
}

// Reflectance at normal incidence, F0 = ((eta - 1) / (eta + 1))^2: what
// renderers call "F0" or "specular reflectance" for a dielectric.
template <typename T>
T FresnelNormalIncidence(const T& eta) {
  const T a = (eta - T(1.0)) / (eta + T(1.0));
  return a * a;
}

}  // namespace ctfit
