#pragma once
// GGX (Trowbridge-Reitz) microfacet distribution, normalized: the
// distribution of glTF 2.0, MaterialX standard_surface and Blender's
// Principled BSDF, which ctfit exports to (export/conversion.h).
//
// Reference: B. Walter, S. R. Marschner, H. Li, K. E. Torrance, "Microfacet
// Models for Refraction through Rough Surfaces", EGSR 2007, eq. (33);
// T. S. Trowbridge and K. P. Reitz, JOSA 65(5), 1975.
//   D(h) = alpha^2 / (pi ((n.h)^2 (alpha^2 - 1) + 1)^2)
// which is eq. (33)'s alpha^2 / (pi cos^4 (alpha^2 + tan^2)^2) with tan^2
// written through cos^2.
//
// Normalization: D is a density of microfacet normals over projected area,
// int D(h) (n.h) dOmega_h = 1 over the hemisphere (unlike ctfit's own Beckmann
// D in beckmann.h, which has no 1/pi); D(n) = 1 / (pi alpha^2).

#include <cmath>

namespace ctfit {

// D(n.h, alpha), in 1/sr.
//   n_dot_h : cosine between the normal and the half vector, in [-1, 1];
//             values <= 0 (h below the surface) give 0.
//   alpha   : GGX width, > 0 (glTF: roughness^2).
// No division by zero: the denominator's (n.h)^2 (alpha^2 - 1) + 1 lies
// between alpha^2 and 1.
template <typename T>
T GgxD(const T& n_dot_h, const T& alpha) {
  if (n_dot_h <= T(0.0)) return T(0.0);
  const T a2 = alpha * alpha;
  const T t = n_dot_h * n_dot_h * (a2 - T(1.0)) + T(1.0);
  return a2 / (T(M_PI) * t * t);
}

}  // namespace ctfit
