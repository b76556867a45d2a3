#pragma once
// Blinn's geometric attenuation (masking and shadowing of V-groove microfacets).
//
// Reference: J. F. Blinn, "Models of light reflection for computer synthesized
// pictures", SIGGRAPH 1977; Cook and Torrance 1982, eq. (G).
//   G  = min(1, Gm, Gs)
//   Gm = 2 (n.h)(n.l) / (h.l)     (the lecture's masking term)
//   Gs = 2 (n.h)(n.v) / (h.l)     (the lecture's shadowing term)
// h is the half vector, so h.l = h.v.

#include <cmath>

namespace ctfit {

// G in [0, 1] from the four cosines.
//   n_dot_h, n_dot_l, n_dot_v : cosines with the normal, each in [-1, 1].
//   h_dot_l                   : cosine between half vector and light, in (0, 1].
// Degenerate input: any of the three normal cosines <= 0, or h_dot_l <= 0
// (l = -v, h undefined) gives G = 0: no light reaches or leaves the facet.
template <typename T>
T BlinnG(const T& n_dot_h, const T& n_dot_l, const T& n_dot_v, const T& h_dot_l) {
  using std::fmin;
  if (n_dot_h <= T(0.0) || n_dot_l <= T(0.0) || n_dot_v <= T(0.0) || h_dot_l <= T(0.0)) {
    return T(0.0);
  }
  const T g_masking = T(2.0) * n_dot_h * n_dot_l / h_dot_l;
  const T g_shadowing = T(2.0) * n_dot_h * n_dot_v / h_dot_l;
  return fmin(T(1.0), fmin(g_masking, g_shadowing));
}

}  // namespace ctfit
