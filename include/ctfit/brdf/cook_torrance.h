#pragma once
// The lecture's Cook-Torrance shading model: the one formula ctfit renders and
// fits. Written once over the scalar type T so that the renderer (double) and the
// Ceres residuals (ceres::Jet) evaluate the same code.
//
// Reference: R. L. Cook and K. E. Torrance, ACM TOG 1(1), 1982; J. F. Blinn,
// SIGGRAPH 1977; the lecture this project follows.
//   S = F D G / (n.v)
//   I = ambient + kd (n.l) + ks Is S            per color channel, linear units
// with D = BeckmannD (beckmann.h, no 1/pi), G = BlinnG (geometry_term.h) and
// F = FresnelDielectric (fresnel.h) at the cosine chosen by FresnelAngle.
//
// Constant factors (conventions, recorded in every JSON as model.formula):
//   - D carries no 1/pi; S is divided by n.v only (Cook-Torrance's 1/pi and the
//     4 of later microfacet papers are absent), so ks absorbs them.
//   - Is is the light's intensity. ctfit divides each image by its light's RGB
//     intensity before fitting, so in the fit Is = 1 and kd, ks, ambient are
//     in units of the light's intensity.
//   - The diffuse term is kd (n.l) without 1/pi: kd is the value a pixel facing
//     the light takes, not the Lambertian albedo (albedo = pi kd / Is).
//
// Vectors are unit length, in the camera frame (docs/conventions.md), pointing
// away from the surface: n the normal, l toward the light, v toward the camera.

#include <Eigen/Core>
#include <cmath>

#include "ctfit/brdf/beckmann.h"
#include "ctfit/brdf/fresnel.h"
#include "ctfit/brdf/geometry_term.h"

namespace ctfit {

// Which angle's cosine the Fresnel term takes.
enum class FresnelAngle {
  kIncidence,  // c = n.l, the lecture's choice (ctfit's default)
  kHalf,       // c = v.h, Cook-Torrance 1982
};

// The cosines the model depends on. With v = (0,0,1) and a fixed light these
// depend only on the pixel, so the fitter computes them once per pixel.
template <typename T>
struct ShadingCosines {
  T n_dot_l;
  T n_dot_v;
  T n_dot_h;
  T v_dot_h;  // = l.h, since h bisects l and v
};

// Squared length of l + v below which the half vector is undefined (l = -v).
inline constexpr double kMinHalfVectorNorm2 = 1e-12;

// The cosines from unit vectors n, l, v (any T). If l = -v the half vector is
// undefined: n_dot_h = v_dot_h = 0, which makes the specular term 0.
template <typename T>
ShadingCosines<T> ComputeShadingCosines(const Eigen::Matrix<T, 3, 1>& n,
                                        const Eigen::Matrix<T, 3, 1>& l,
                                        const Eigen::Matrix<T, 3, 1>& v) {
  using std::sqrt;
  ShadingCosines<T> c;
  c.n_dot_l = n.dot(l);
  c.n_dot_v = n.dot(v);
  const Eigen::Matrix<T, 3, 1> l_plus_v = l + v;
  const T norm2 = l_plus_v.squaredNorm();
  if (norm2 < T(kMinHalfVectorNorm2)) {
    c.n_dot_h = T(0.0);
    c.v_dot_h = T(0.0);
    return c;
  }
  const Eigen::Matrix<T, 3, 1> h = l_plus_v / sqrt(norm2);
  c.n_dot_h = n.dot(h);
  c.v_dot_h = v.dot(h);
  return c;
}

// The specular factor S = F D G / (n.v), unitless, >= 0.
//   m   : RMS slope (> 0);  eta : relative refractive index (> 1).
// Degenerate input: n.l <= 0 (light behind the surface) or n.v <= 0 (surface
// turned away from the camera) gives S = 0. At the rim (n.v -> 0+) S stays
// bounded because G <= Gs = 2 (n.h)(n.v)/(h.l).
template <typename T>
T CookTorranceS(const ShadingCosines<T>& c, const T& m, const T& eta, FresnelAngle angle) {
  if (c.n_dot_l <= T(0.0) || c.n_dot_v <= T(0.0) || c.n_dot_h <= T(0.0)) {
    return T(0.0);
  }
  const T fresnel_cosine = angle == FresnelAngle::kIncidence ? c.n_dot_l : c.v_dot_h;
  const T f = FresnelDielectric(fresnel_cosine, eta);
  const T d = BeckmannD(c.n_dot_h, m);
  const T g = BlinnG(c.n_dot_h, c.n_dot_l, c.n_dot_v, c.v_dot_h);
  return f * d * g / c.n_dot_v;
}

// S's factors other than D: F G / (n.v), 0 where S is 0 (as above). For
// models whose lobes share F and G (cook_torrance_2_model.h): S = this x D.
template <typename T>
T CookTorranceFresnelGeometry(const ShadingCosines<T>& c, const T& eta, FresnelAngle angle) {
  if (c.n_dot_l <= T(0.0) || c.n_dot_v <= T(0.0) || c.n_dot_h <= T(0.0)) {
    return T(0.0);
  }
  const T fresnel_cosine = angle == FresnelAngle::kIncidence ? c.n_dot_l : c.v_dot_h;
  return FresnelDielectric(fresnel_cosine, eta) *
         BlinnG(c.n_dot_h, c.n_dot_l, c.n_dot_v, c.v_dot_h) / c.n_dot_v;
}

// The lambertian factor max(n.l, 0) (0 for a NaN n.l, as fmax gives). A
// branch, not fmax: for ceres::Jet, fmax also tests both sides for NaN, and
// this runs once per pixel and sub-sample in every residual evaluation.
template <typename T>
T DiffuseCosine(const ShadingCosines<T>& c) {
  return c.n_dot_l > T(0.0) ? c.n_dot_l : T(0.0);
}

// One channel's pixel value I = ambient + kd (n.l) + ks Is S, linear units.
// s is CookTorranceS for the pixel; light_intensity is Is (1 in the fit).
template <typename T>
T CookTorranceChannel(const T& diffuse_cosine,
                      const T& s,
                      const T& ks,
                      const T& kd,
                      const T& ambient,
                      const T& light_intensity) {
  return ambient + kd * diffuse_cosine + ks * light_intensity * s;
}

}  // namespace ctfit
