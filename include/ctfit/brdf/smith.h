#pragma once
// Smith masking-shadowing for the GGX and Beckmann distributions, the
// geometry terms of the renderers ctfit exports to (export/conversion.h);
// ctfit's own model uses Blinn's G (geometry_term.h) instead.
//
// Reference: B. Walter, S. R. Marschner, H. Li, K. E. Torrance, "Microfacet
// Models for Refraction through Rough Surfaces", EGSR 2007: G1 for GGX,
// eq. (34); the rational approximation of G1 for Beckmann, eq. (27). The
// separable GGX visibility follows the glTF 2.0 specification, Appendix B
// (BRDF implementation, "V_GGX").
//
// Both are "separable": G(l, v) = G1(l) G1(v). The side condition of
// Walter's chi+(v.h / v.n) is left to the caller; it holds for h the half
// vector of l and v above the surface.

#include <cmath>

namespace ctfit {

// Smith G1 for GGX, unitless in [0, 1]:
//   G1 = 2 (n.x) / (n.x + sqrt(alpha^2 + (1 - alpha^2) (n.x)^2))
// (Walter's 2 / (1 + sqrt(1 + alpha^2 tan^2)) multiplied through by n.x).
//   n_dot_x : cosine between the normal and l or v; <= 0 gives 0.
//   alpha   : GGX width, > 0.
// G1 = 1 at normal incidence and falls to 0 at grazing.
template <typename T>
T SmithGgxG1(const T& n_dot_x, const T& alpha) {
  using std::sqrt;
  if (n_dot_x <= T(0.0)) return T(0.0);
  const T a2 = alpha * alpha;
  return T(2.0) * n_dot_x / (n_dot_x + sqrt(a2 + (T(1.0) - a2) * n_dot_x * n_dot_x));
}

// The visibility V = G1(l) G1(v) / (4 (n.l)(n.v)) for GGX, in the form glTF's
// Appendix B writes it, with the 4 (n.l)(n.v) cancelled:
//   V = 1 / ((n.l + sqrt(alpha^2 + (1 - alpha^2)(n.l)^2))
//            (n.v + sqrt(alpha^2 + (1 - alpha^2)(n.v)^2)))
// so that a BRDF is F D V. The cancelled form stays finite as n.l or n.v goes
// to 0, where G1 / (n.x) would be 0/0.
//   n_dot_l, n_dot_v : cosines with the normal; either <= 0 gives 0.
//   alpha            : GGX width, > 0.
template <typename T>
T SmithGgxVisibility(const T& n_dot_l, const T& n_dot_v, const T& alpha) {
  using std::sqrt;
  if (n_dot_l <= T(0.0) || n_dot_v <= T(0.0)) return T(0.0);
  const T a2 = alpha * alpha;
  const T gl = n_dot_l + sqrt(a2 + (T(1.0) - a2) * n_dot_l * n_dot_l);
  const T gv = n_dot_v + sqrt(a2 + (T(1.0) - a2) * n_dot_v * n_dot_v);
  return T(1.0) / (gl * gv);
}

// The height-correlated Smith visibility for GGX, the form glTF 2.0's
// Appendix B ("Specular BRDF") now specifies and three.js evaluates
// (V_GGX_SmithCorrelated): E. Heitz, "Understanding the Masking-Shadowing
// Function in Microfacet-Based BRDFs", JCGT 3(2), 2014, eq. (99), with the
// 4 (n.l)(n.v) of the BRDF cancelled:
//   V = 1 / (2 (n.v sqrt(alpha^2 + (1 - alpha^2)(n.l)^2)
//             + n.l sqrt(alpha^2 + (1 - alpha^2)(n.v)^2)))
// It lets more light through than the separable form (the masking of l and
// v is correlated): the two agree at normal incidence, V = 1/4 there.
//   n_dot_l, n_dot_v : cosines with the normal; either <= 0 gives 0.
//   alpha            : GGX width, > 0.
template <typename T>
T SmithGgxVisibilityHeightCorrelated(const T& n_dot_l, const T& n_dot_v, const T& alpha) {
  using std::sqrt;
  if (n_dot_l <= T(0.0) || n_dot_v <= T(0.0)) return T(0.0);
  const T a2 = alpha * alpha;
  const T gv = n_dot_l * sqrt(a2 + (T(1.0) - a2) * n_dot_v * n_dot_v);
  const T gl = n_dot_v * sqrt(a2 + (T(1.0) - a2) * n_dot_l * n_dot_l);
  return T(0.5) / (gv + gl);
}

// Smith G1 for the (normalized) Beckmann distribution with Walter et al.'s
// rational approximation of the exact 2 / (1 + erf(a) + exp(-a^2) / (a sqrt(pi))),
// as Mitsuba 3 evaluates it:
//   a  = 1 / (alpha tan(theta))
//   G1 = (3.535 a + 2.181 a^2) / (1 + 2.276 a + 2.577 a^2)   for a < 1.6, else 1
//   cos_theta : cosine between the normal and l or v; <= 0 gives 0.
//   alpha     : Beckmann RMS slope (= ctfit's m), > 0.
// At normal incidence (tan = 0, a infinite) G1 = 1; that case is caught from
// sin^2 = 1 - cos^2 before the square root, which keeps Jets finite there.
template <typename T>
T BeckmannSmithG1(const T& cos_theta, const T& alpha) {
  using std::sqrt;
  if (cos_theta <= T(0.0)) return T(0.0);
  const T sin2 = T(1.0) - cos_theta * cos_theta;
  if (sin2 <= T(0.0)) return T(1.0);
  const T tan_theta = sqrt(sin2) / cos_theta;
  const T a = T(1.0) / (alpha * tan_theta);
  if (a >= T(1.6)) return T(1.0);
  return (T(3.535) * a + T(2.181) * a * a) / (T(1.0) + T(2.276) * a + T(2.577) * a * a);
}

}  // namespace ctfit
