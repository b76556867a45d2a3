// The glTF 2.0 BRDF (Appendix B with KHR_materials_ior/_specular) against
// hand-worked values, and the fitted GltfPbrModel against it.
#include "ctfit/brdf/gltf_pbr.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace ctfit {
namespace {

ShadingCosines<double> Cosines(const Eigen::Vector3d& n, const Eigen::Vector3d& l) {
  return ComputeShadingCosines<double>(n, l.normalized(), Eigen::Vector3d(0, 0, 1));
}

// specular 0: no layer, the diffuse is baseColor/pi, Lambert.
TEST(GltfPbr, WithoutSpecularIsLambertOfBaseColorOverPi) {
  GltfPbrInputs in;
  in.base_color = {0.6, 0.4, 0.2};
  in.metallic = 0.0;
  in.specular = 0.0;
  const Eigen::Vector3d l = Eigen::Vector3d(0.3, 0.2, 1).normalized();
  const Eigen::Vector3d f = GltfPbrReflectance(in, Cosines({0, 0, 1}, l));
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(f[c], in.base_color[c] / M_PI * l.z(), 1e-15);
}

// Light, view and normal aligned (v.h = 1, fresnel_w = 0, n.h = 1): by hand,
// D = 1/(pi alpha^2), V = 1/4, F = F0 = 0.04 for ior 1.5, so
//   f = 0.04 / (4 pi alpha^2) + (1 - 0.04) baseColor / pi,
// and a metal reflects F = baseColor: f = baseColor / (4 pi alpha^2).
TEST(GltfPbr, NormalIncidenceByHand) {
  GltfPbrInputs in;
  in.base_color = {0.5, 0.3, 0.2};
  in.roughness = 0.5;  // alpha 0.25
  in.metallic = 0.0;
  const ShadingCosines<double> c = Cosines({0, 0, 1}, {0, 0, 1});
  const double lobe = 1.0 / (4 * M_PI * 0.25 * 0.25);
  Eigen::Vector3d f = GltfPbrReflectance(in, c);
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(f[k], 0.04 * lobe + 0.96 * in.base_color[k] / M_PI, 1e-12);
  in.metallic = 1.0;
  f = GltfPbrReflectance(in, c);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(f[k], in.base_color[k] * lobe, 1e-12);
}

// KHR_materials_specular: specularFactor s scales F0 and F90 (f90 = s) and
// the diffuse keeps 1 - s max(F); specularColorFactor scales F0 only.
TEST(GltfPbr, SpecularFactorAndColorFollowTheExtension) {
  GltfPbrInputs in;
  in.base_color = {0.5, 0.5, 0.5};
  in.roughness = 0.4;
  in.metallic = 0.0;
  in.specular = 0.5;
  in.specular_color = {2.0, 1.0, 0.5};
  const Eigen::Vector3d l = Eigen::Vector3d(0.7, 0.0, 0.7).normalized();
  const ShadingCosines<double> c = Cosines(Eigen::Vector3d(0.35, 0, 1).normalized(), l);
  const double w = std::pow(1 - c.v_dot_h, 5);
  const double lobe = GltfSpecularBrdf(c, 0.16);
  const Eigen::Vector3d f = GltfPbrReflectance(in, c);
  Eigen::Vector3d fresnel;
  for (int k = 0; k < 3; ++k) {
    const double f0 = std::min(0.04 * in.specular_color[k], 1.0) * 0.5;
    fresnel[k] = f0 + (0.5 - f0) * w;
  }
  for (int k = 0; k < 3; ++k) {
    const double expected = (fresnel[k] * lobe + (1 - fresnel.maxCoeff()) * 0.5 / M_PI) * c.n_dot_l;
    EXPECT_NEAR(f[k], expected, 1e-14);
  }
}

// The fitted model is Appendix B at metallic 0, specular 1, white specular
// color, under a light of irradiance E: I_c = ambient_c + E f_c (n.l), with
// kd_c = E baseColor_c / pi. Checked over random normals and lights.
TEST(GltfPbrModel, IsTheSpecificationsBrdfUnderALightScale) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  const double e = 2.5;
  double p[kNumMaterialParameters] = {0.35, 1.7, e, 0.2, 0.1, 0.05, 0.01, 0.02, 0.03, e, e};
  const GltfPbrInputs in = GltfInputsOfSlots(p);
  EXPECT_NEAR(in.base_color.x(), M_PI * 0.2 / e, 1e-15);
  int lit = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Vector3d n = Eigen::Vector3d(u(rng), u(rng), std::abs(u(rng)) + 0.05).normalized();
    const Eigen::Vector3d l = Eigen::Vector3d(u(rng), u(rng), std::abs(u(rng))).normalized();
    const ShadingCosines<double> c = ComputeShadingCosines<double>(n, l, {0, 0, 1});
    const auto basis = GltfPbrModel::Basis(c, p, FresnelAngle::kHalf);
    const Eigen::Vector3d f = GltfPbrReflectance(in, c);
    for (int ch = 0; ch < 3; ++ch) {
      const double model = ModelChannel<GltfPbrModel>(basis, p, ch, false);
      EXPECT_NEAR(model, p[GltfPbrModel::OffsetSlot(ch)] + e * f[ch], 1e-12 * (1 + e * f[ch]));
    }
    lit += c.n_dot_l > 0;
  }
  EXPECT_GT(lit, 50);
}

TEST(GltfPbrModel, SlotsCarryGltfNamesAndDomains) {
  EXPECT_STREQ(GltfPbrModel::Parameter(kParamM).name, "roughness");
  EXPECT_STREQ(GltfPbrModel::Parameter(kParamEta).name, "ior");
  EXPECT_STREQ(GltfPbrModel::Parameter(kParamKs).name, "light_scale");
  EXPECT_EQ(GltfPbrModel::Parameter(kParamM).upper, 1.0);
  EXPECT_GT(GltfPbrModel::Parameter(kParamM).lower, 0.0);
}

}  // namespace
}  // namespace ctfit
