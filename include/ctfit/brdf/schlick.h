#pragma once
// Schlick's approximation of the Fresnel reflectance, the Fresnel term of
// glTF 2.0 (Appendix B), which ctfit exports to (export/conversion.h); ctfit's
// own model uses the exact dielectric Fresnel (fresnel.h).
//
// Reference: C. Schlick, "An Inexpensive BRDF Model for Physically-based
// Rendering", Computer Graphics Forum 13(3), 1994, pp. 233-246:
//   F = F0 + (1 - F0) (1 - c)^5
// with F0 the reflectance at normal incidence (FresnelNormalIncidence in
// fresnel.h for a dielectric) and c the cosine of the angle of incidence
// (glTF takes c = v.h).

#include <cmath>

namespace ctfit {

// F(F0, c), unitless in [F0, 1] for F0 in [0, 1].
//   f0        : reflectance at normal incidence, in [0, 1].
//   cos_theta : cosine of the angle of incidence, clamped to [0, 1] (a
//               negative cosine, light from behind the facet, reads as
//               grazing: F = 1).
// F = F0 at c = 1 and F = 1 at c = 0.
template <typename T>
T SchlickFresnel(const T& f0, const T& cos_theta) {
  using std::fmax;
  using std::fmin;
  const T x = T(1.0) - fmin(fmax(cos_theta, T(0.0)), T(1.0));
  return f0 + (T(1.0) - f0) * x * x * x * x * x;
}

}  // namespace ctfit
