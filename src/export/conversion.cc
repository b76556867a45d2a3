// Converting a material to the export targets' models (conversion.h): each
// target's BRDF from the brdf/ terms, and the least-squares fit of its
// parameters to ctfit's BRDF over fixed direction pairs.
#include "ctfit/export/conversion.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "ctfit/brdf/beckmann.h"
#include "ctfit/brdf/cook_torrance.h"
#include "ctfit/brdf/fresnel.h"
#include "ctfit/brdf/ggx.h"
#include "ctfit/brdf/schlick.h"
#include "ctfit/brdf/smith.h"
#include "ctfit/geometry/sphere.h"
#include "ctfit/util/enum_names.h"

namespace ctfit {
namespace {

// Direction pairs (l, v) on the hemisphere about n = +z: l uniform; v
// uniform for half of them and within about 2 alpha of l's mirror direction
// for the other half, where a sharp lobe lives. The fit and the stated
// mismatch use this one distribution (with different seeds).
std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> SamplePairs(double alpha,
                                                                     int count,
                                                                     unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto direction = [&] {
    const double mu = 1.0 - u(rng), phi = 2 * M_PI * u(rng), s = std::sqrt(1 - mu * mu);
    return Eigen::Vector3d(s * std::cos(phi), s * std::sin(phi), mu);
  };
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> out;
  out.reserve(size_t(std::max(count, 0)));
  while (int(out.size()) < count) {
    const Eigen::Vector3d l = direction();
    Eigen::Vector3d v = direction();
    if (out.size() % 2 == 0) {
      const Eigen::Vector3d mirror(-l.x(), -l.y(), l.z());
      v = (mirror + 2.0 * std::max(alpha, 0.01) * Eigen::Vector3d(u(rng) - 0.5, u(rng) - 0.5, 0))
              .normalized();
      if (v.z() <= 0) continue;
    }
    out.emplace_back(l, v);
  }
  return out;
}

struct ReflectanceResidual {
  const Material* material;
  TargetModel model;
  const std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>>* pairs;
  std::vector<Eigen::Vector3d> reference;  // ctfit's f (n.l)(n.v) per pair
  double scale;                            // 1 / RMS of the reference

  // x = (alpha, specular k, albedo factor b); alpha fixed (= m) for
  // roughplastic. Residuals: the RGB difference of f (n.l)(n.v) per pair.
  bool operator()(const double* x, double* residuals) const {
    TargetParameters p = Parameters(x);
    for (size_t i = 0; i < pairs->size(); ++i) {
      const auto& [l, v] = (*pairs)[i];
      const Eigen::Vector3d d = TargetReflectance(p, l, v) * v.z() - reference[i];
      for (int c = 0; c < 3; ++c) residuals[3 * i + c] = d[c] * scale;
    }
    return true;
  }

  TargetParameters Parameters(const double* x) const {
    TargetParameters p;
    p.model = model;
    p.ior = material->eta;
    p.f0 = FresnelNormalIncidence(material->eta);
    p.alpha = model == TargetModel::kRoughPlastic ? material->m : x[0];
    p.specular = x[1];
    p.albedo = x[2] * M_PI * material->kd;
    return p;
  }
};

constexpr int kMismatchPairs = 100000;

}  // namespace

const char* TargetModelName(TargetModel t) {
  static constexpr EnumName<TargetModel> kNames[] = {
      {TargetModel::kGltf, "gltf-pbr-metallic-roughness (GGX, Smith, Schlick)"},
      {TargetModel::kStandardSurface, "standard-surface (GGX, Smith, exact dielectric Fresnel)"},
      {TargetModel::kRoughPlastic,
       "mitsuba-roughplastic (Beckmann, Smith, exact dielectric Fresnel)"},
  };
  return NameOf(t, kNames);
}

Eigen::Vector3d CtfitReflectance(const Material& material,
                                 const Eigen::Vector3d& l,
                                 const Eigen::Vector3d& v) {
  const Eigen::Vector3d n(0, 0, 1);
  if (l.z() <= 0 || v.z() <= 0) return Eigen::Vector3d::Zero();
  const ShadingCosines<double> c = ComputeShadingCosines<double>(n, l, v);
  const double s = CookTorranceS(c, material.m, material.eta, material.fresnel_angle);
  // I = kd (n.l) + ks S for unit light: that is f (n.l) already.
  return material.kd * c.n_dot_l + material.ks * s;
}

Eigen::Vector3d TargetReflectance(const TargetParameters& p,
                                  const Eigen::Vector3d& l,
                                  const Eigen::Vector3d& v) {
  if (l.z() <= 0 || v.z() <= 0) return Eigen::Vector3d::Zero();
  const Eigen::Vector3d h = (l + v).normalized();
  const double nl = l.z(), nv = v.z(), nh = h.z(), vh = std::max(0.0, v.dot(h));
  double specular = 0.0, diffuse_weight = 1.0;
  switch (p.model) {
    case TargetModel::kGltf: {
      // glTF 2.0 Appendix B with KHR_materials_specular: specularFactor s
      // scales the layer, specularColorFactor c scales F0 (clamped to 1):
      // f = (1 - s max(F)) base/pi + s F D V.
      const double s = std::min(p.specular, 1.0), color = std::max(p.specular, 1.0);
      const double f = SchlickFresnel(std::min(p.f0 * color, 1.0), vh);
      specular = s * f * GgxD(nh, p.alpha) * SmithGgxVisibility(nl, nv, p.alpha);
      diffuse_weight = 1.0 - s * f;
      break;
    }
    case TargetModel::kStandardSurface: {
      const double f = FresnelDielectric(vh, p.ior);
      specular = p.specular * f * GgxD(nh, p.alpha) * SmithGgxVisibility(nl, nv, p.alpha);
      diffuse_weight = 1.0 - std::min(1.0, p.specular * f);
      break;
    }
    case TargetModel::kRoughPlastic: {
      // F D G / (4 (n.l)(n.v)) with normalized Beckmann D and Smith G; the
      // diffuse base seen through the interface on the way in and out.
      const double f = FresnelDielectric(vh, p.ior);
      const double d = BeckmannD(nh, p.alpha) / M_PI;
      const double g = BeckmannSmithG1(nl, p.alpha) * BeckmannSmithG1(nv, p.alpha);
      specular = p.specular * f * d * g / (4.0 * nl * nv);
      diffuse_weight = (1.0 - FresnelDielectric(nl, p.ior)) * (1.0 - FresnelDielectric(nv, p.ior));
      break;
    }
  }
  return (p.albedo / M_PI * diffuse_weight + specular * p.specular_tint) * nl;
}

TargetParameters ConvertMaterial(const Material& colored, TargetModel target) {
  colored.Check();
  // The targets' specular layers are scalar: fit them to the material with
  // ks at its luminance, then tint each channel (TargetParameters).
  Material material = colored;
  if (colored.colored_specular) material.SetScalarKs(colored.ks_luminance());
  constexpr int kFitPairs = 2000;
  const auto pairs = SamplePairs(material.m, kFitPairs, 2);
  auto* functor = new ReflectanceResidual{&material, target, &pairs, {}, 1.0};
  double sum2 = 0.0;
  for (const auto& [l, v] : pairs) {
    functor->reference.push_back(CtfitReflectance(material, l, v) * v.z());
    sum2 += functor->reference.back().squaredNorm();
  }
  functor->scale = sum2 > 0 ? 1.0 / std::sqrt(sum2 / double(3 * pairs.size())) : 1.0;

  // Start from the exact constant factors and alpha = m.
  double x[3] = {material.m, 4.0 * M_PI * material.ks.x(), 1.0};
  ceres::Problem problem;
  problem.AddResidualBlock(
      new ceres::NumericDiffCostFunction<ReflectanceResidual, ceres::CENTRAL, ceres::DYNAMIC, 3>(
          functor, ceres::TAKE_OWNERSHIP, int(3 * pairs.size())),
      nullptr,
      x);
  problem.SetParameterLowerBound(x, 0, 1e-3);
  problem.SetParameterUpperBound(x, 0, 1.0);
  problem.SetParameterLowerBound(x, 1, 0.0);
  problem.SetParameterLowerBound(x, 2, 0.0);
  if (target == TargetModel::kRoughPlastic)
    problem.SetManifold(x, new ceres::SubsetManifold(3, {0}));
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = 100;
  options.logging_type = ceres::SILENT;
  options.num_threads = 1;
  ceres::Solver::Summary summary;
  if (material.ks.x() > 0 || target != TargetModel::kRoughPlastic)
    ceres::Solve(options, &problem, &summary);

  TargetParameters p = functor->Parameters(x);
  p.roughness = target == TargetModel::kRoughPlastic ? p.alpha : std::sqrt(p.alpha);
  p.exact_albedo_factor = M_PI;
  p.exact_specular_factor = 4.0 * M_PI;
  // The stated mismatch: a fixed, large sample of MeasureMismatch's pairs
  // (tests check it with other seeds).
  if (colored.colored_specular && material.ks.x() > 0)
    p.specular_tint = colored.ks / material.ks.x();
  p.mismatch = MeasureMismatch(colored, p, kMismatchPairs, 1);
  return p;
}

double MeasureMismatch(const Material& material,
                       const TargetParameters& p,
                       int count,
                       unsigned seed) {
  double diff2 = 0.0, ref2 = 0.0;
  for (const auto& [l, v] : SamplePairs(material.m, count, seed)) {
    // Weighted by n.v as well as n.l: f (n.l)(n.v) is the flux a pair of
    // solid angles exchanges. Without it the RMS is ruled by grazing views,
    // where Cook-Torrance's 1/(n.v) with Blinn's G grows without bound while
    // Smith's G goes to 0.
    const Eigen::Vector3d c = CtfitReflectance(material, l, v) * v.z();
    diff2 += (TargetReflectance(p, l, v) * v.z() - c).squaredNorm();
    ref2 += c.squaredNorm();
  }
  return ref2 > 0 ? std::sqrt(diff2 / ref2) : 0.0;
}

}  // namespace ctfit
