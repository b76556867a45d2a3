#pragma once
// Blender 3.4 Cycles' Principled BSDF (v1), exactly, for what a delta light (a Sun of angle
// 0) evaluates on an opaque material: Metallic in [0, 1], Transmission, Subsurface, Sheen,
// Clearcoat and Anisotropic 0, distribution "GGX" (single scatter, the node's default in 3.x;
// "Multiscatter GGX" adds a stochastic multiple-scattering walk that no closed form gives).
//
// Sources (Blender 3.4.1, Debian's blender_3.4.1+dfsg source package):
//   intern/cycles/kernel/svm/closure.h, svm_node_closure_bsdf, case CLOSURE_BSDF_PRINCIPLED_ID:
//     the closures, their weights and inputs;
//   intern/cycles/kernel/closure/bsdf_principled_diffuse.h,
//     bsdf_principled_diffuse_compute_brdf: the diffuse lobe;
//   intern/cycles/kernel/closure/bsdf_microfacet.h, bsdf_microfacet_ggx_fresnel_setup,
//     bsdf_microfacet_ggx_eval / _eval_reflect, reflection_color: the specular lobe;
//   intern/cycles/kernel/closure/bsdf_util.h, fresnel_dielectric_cos, schlick_fresnel,
//     interpolate_fresnel_color.
// Checked against Blender 3.4.1 renders by tests/external/blender (External.Blender.Principled;
// relative RMS ~3e-4 at pixel centres, the rest being Cycles' 0.005 px filter jitter).
//
// What follows for an exporter:
//   - the diffuse lobe is Burley's, not Lambert: at normal incidence it is base/pi, toward
//     grazing angles it is darker (rough = 0) or has a retro-reflective rim (rough > 0);
//   - the diffuse lobe is NOT dimmed by the specular one: the closures simply add;
//   - the IOR input does nothing to reflection (it feeds only Transmission's Fresnel);
//     the specular lobe's Fresnel comes from Specular alone: F0 = 0.08 Specular;
//   - Python's default_value does not clamp to the sockets' [0, 1] ranges and the kernel
//     clamps only the specular colour cspec0 (and Metallic in the diffuse weight): Specular
//     8 renders F0 = 0.64, not "8 times a physical layer"; Base Color above 1 renders as is.
//
// All functions return f (n.l), the BRDF times the cosine at the light, linear RGB per unit
// irradiance, for unit vectors n, l (toward the light) and v (toward the viewer): the value a
// pixel takes under a Sun of strength 1 (Cycles' sun strength is irradiance, W/m^2).

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

namespace ctfit {

// The Principled node's inputs this model covers (3.x names).
struct BlenderPrincipledInputs {
  Eigen::Vector3d base_color{0.8, 0.8, 0.8};  // "Base Color", linear RGB
  double metallic = 0.0;                      // "Metallic"
  double specular = 0.5;                      // "Specular" (0.5: F0 = 0.04, ior 1.5)
  double specular_tint = 0.0;                 // "Specular Tint": F0 toward the base's hue
  double roughness = 0.5;                     // "Roughness": GGX alpha = roughness^2
};

// CLOSURE_WEIGHT_CUTOFF (kernel/svm/types.h): closures below it are not created.
constexpr double kBlenderClosureWeightCutoff = 1e-5;

// schlick_fresnel (bsdf_util.h): (1 - c)^5 with 1 - c clamped to [0, 1].
inline double BlenderSchlickWeight(double c) {
  const double m = std::clamp(1.0 - c, 0.0, 1.0);
  return m * m * m * m * m;
}

// fresnel_dielectric_cos (bsdf_util.h): unpolarized dielectric Fresnel at cosine |c|, 1
// where no refracted ray exists.
inline double BlenderFresnelDielectric(double c, double eta) {
  c = std::abs(c);
  const double g2 = eta * eta - 1.0 + c * c;
  if (g2 <= 0.0) return 1.0;
  const double g = std::sqrt(g2);
  const double a = (g - c) / (g + c);
  const double b = (c * (g + c) - 1.0) / (c * (g - c) + 1.0);
  return 0.5 * a * a * (1.0 + b * b);
}

// The index the specular lobe's Fresnel uses (svm/closure.h: bsdf->ior), from Specular
// alone: ior = 2 / (1 - sqrt(0.08 Specular)) - 1, i.e. ((ior - 1)/(ior + 1))^2 = 0.08
// Specular. Specular 0.5 is ior 1.5; Specular >= 12.5 has no such index (negative here).
inline double BlenderSpecularIor(double specular) {
  return 2.0 / (1.0 - std::sqrt(std::max(0.08 * specular, 0.0))) - 1.0;
}

// cspec0, the specular colour at normal incidence (svm/closure.h; saturated by
// bsdf_microfacet_ggx_fresnel_setup): mix of 0.08 Specular (tinted toward base/lum, lum =
// 0.3 R + 0.6 G + 0.1 B, by Specular Tint) and Base Color by Metallic.
inline Eigen::Vector3d BlenderSpecularColor0(const BlenderPrincipledInputs& p) {
  const Eigen::Vector3d& b = p.base_color;
  const double lum = 0.3 * b.x() + 0.6 * b.y() + 0.1 * b.z();
  const Eigen::Vector3d tint = lum > 0.0 ? Eigen::Vector3d(b / lum) : Eigen::Vector3d::Ones();
  const Eigen::Vector3d tmp =
      Eigen::Vector3d::Constant(1.0 - p.specular_tint) + tint * p.specular_tint;
  const Eigen::Vector3d c = p.specular * 0.08 * tmp * (1.0 - p.metallic) + b * p.metallic;
  return c.cwiseMax(0.0).cwiseMin(1.0);
}

// The diffuse closure, times n.l (bsdf_principled_diffuse_compute_brdf, components FULL):
//   base (1 - sat(Metallic)) (n.l)/pi [(1 - FV/2)(1 - FL/2) + RR (FL + FV + FL FV (RR - 1))]
// with FL, FV the Schlick weights of n.l, n.v and RR = roughness (l.v + 1) = 2 roughness
// (l.h)^2. Zero for n.l <= 0. Roughness is not clamped here (the kernel does not).
inline Eigen::Vector3d BlenderPrincipledDiffuse(const BlenderPrincipledInputs& p,
                                                const Eigen::Vector3d& n,
                                                const Eigen::Vector3d& l,
                                                const Eigen::Vector3d& v) {
  const double nl = n.dot(l);
  const double weight = 1.0 - std::clamp(p.metallic, 0.0, 1.0);  // diffuse_weight
  if (nl <= 0.0 || weight <= kBlenderClosureWeightCutoff) return Eigen::Vector3d::Zero();
  const double fl = BlenderSchlickWeight(nl), fv = BlenderSchlickWeight(n.dot(v));
  const double rr = p.roughness * (l.dot(v) + 1.0);
  const double f = (1.0 - 0.5 * fv) * (1.0 - 0.5 * fl) + rr * (fl + fv + fl * fv * (rr - 1.0));
  return p.base_color * (weight * f * nl / M_PI);
}

// The specular closure, times n.l (bsdf_microfacet_ggx_eval_reflect, isotropic):
//   F G D / (4 n.v),  alpha = min(roughness^2, 1),
//   D = alpha^2 / (pi ((n.h)^2 (alpha^2 - 1) + 1)^2)   (GGX; Cycles writes it with tan^2),
//   G = G1(n.v) G1(n.l), G1(c) = 2 / (1 + sqrt(1 + alpha^2 (1 - c^2)/c^2))  (separable Smith,
//       not height-correlated),
//   F = cspec0 (1 - FH) + FH, FH = (Fdiel(l.h, ior) - F0)/(1 - F0), F0 = Fdiel(1, ior),
//       ior = BlenderSpecularIor(Specular)  (interpolate_fresnel_color).
// Zero where n.l <= 0 or n.v <= 0, where alpha^2 <= 1e-7 (roughness below ~0.0178 is a
// mirror, which a delta light never hits), and where Specular and Metallic are both at or
// below the closure cutoff.
inline Eigen::Vector3d BlenderPrincipledSpecular(const BlenderPrincipledInputs& p,
                                                 const Eigen::Vector3d& n,
                                                 const Eigen::Vector3d& l,
                                                 const Eigen::Vector3d& v) {
  const double nl = n.dot(l), nv = n.dot(v);
  const double alpha = std::clamp(p.roughness * p.roughness, 0.0, 1.0);
  const double a2 = alpha * alpha;
  const bool present =
      p.specular > kBlenderClosureWeightCutoff || p.metallic > kBlenderClosureWeightCutoff;
  if (!present || nl <= 0.0 || nv <= 0.0 || a2 <= 1e-7) return Eigen::Vector3d::Zero();
  const Eigen::Vector3d h = (l + v).normalized();
  const double nh = n.dot(h);
  const double t = nh * nh * (a2 - 1.0) + 1.0;
  const double d = a2 / (M_PI * t * t);
  auto g1 = [a2](double c) { return 2.0 / (1.0 + std::sqrt(1.0 + a2 * (1.0 - c * c) / (c * c))); };
  // Specular >= 12.5 (F0 = 0.08 Specular >= 1) has no index: Blender 3.4.1
  // renders F = 1 at every angle there (a render checked it), which fh = 1
  // gives. Just below, F0 within 1e-12 of 1, the ratio below is 0/0 in
  // doubles (the index is ~1e16): fh = 1 there too.
  const double ior = BlenderSpecularIor(p.specular);
  const double f0 = ior > 1.0 && std::isfinite(ior) ? BlenderFresnelDielectric(1.0, ior) : 1.0;
  const double fh =
      1.0 - f0 > 1e-12 ? (BlenderFresnelDielectric(l.dot(h), ior) - f0) / (1.0 - f0) : 1.0;
  const Eigen::Vector3d f = BlenderSpecularColor0(p) * (1.0 - fh) + Eigen::Vector3d::Constant(fh);
  return f * (g1(nv) * g1(nl) * d * 0.25 / nv);
}

// f (n.l) of the whole node: the two closures' sum (neither dims the other).
inline Eigen::Vector3d BlenderPrincipledReflectance(const BlenderPrincipledInputs& p,
                                                    const Eigen::Vector3d& n,
                                                    const Eigen::Vector3d& l,
                                                    const Eigen::Vector3d& v) {
  return BlenderPrincipledDiffuse(p, n, l, v) + BlenderPrincipledSpecular(p, n, l, v);
}

// The Principled inputs that equal ctfit's Cook-Torrance (kd, ks, m, eta; docs/conventions.md)
// exactly for light and view along the normal, where ctfit's f (n.l) is kd + ks F0/m^2:
//   Base Color = pi kd (not clamped: Blender renders values above 1 as they are),
//   Roughness  = sqrt(m)  (GGX alpha = m: the same peak D(n) = 1/(pi m^2) as normalized Beckmann),
//   Specular   = 4 pi ks F0(eta) / 0.08  (F0 = ((eta - 1)/(eta + 1))^2; cspec0 = 4 pi ks F0
//                is exact up to 1, i.e. Specular 12.5; the IOR input is irrelevant),
//   Metallic 0, Specular Tint 0.
// Away from the normal the lobes' shapes differ (Burley against Lambert, GGX and Smith against
// Beckmann and Blinn, a Fresnel that rises to 1 instead of to 4 pi ks); in renders under a
// light near the view this leaves a few percent (tests/external/blender).
inline BlenderPrincipledInputs BlenderPrincipledNormalIncidenceMatch(const Eigen::Vector3d& kd,
                                                                     double ks,
                                                                     double m,
                                                                     double eta) {
  const double r = (eta - 1.0) / (eta + 1.0);
  BlenderPrincipledInputs p;
  p.base_color = M_PI * kd;
  p.roughness = std::sqrt(m);
  p.specular = 4.0 * M_PI * ks * r * r / 0.08;
  p.metallic = 0.0;
  p.specular_tint = 0.0;
  return p;
}

}  // namespace ctfit
