// Converting a material to the export targets' models (conversion.h): each
// target's BRDF from the brdf/ terms, and the least-squares fit of its
// parameters to pictures of the sphere that ctfit's model renders.
#include "ctfit/export/conversion.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <vector>

#include "ctfit/brdf/beckmann.h"
#include "ctfit/brdf/cook_torrance.h"
#include "ctfit/brdf/fresnel.h"
#include "ctfit/brdf/ggx.h"
#include "ctfit/brdf/schlick.h"
#include "ctfit/brdf/smith.h"
#include "ctfit/export/blender_principled.h"
#include "ctfit/geometry/sphere.h"
#include "ctfit/util/enum_names.h"

namespace ctfit {
namespace {

// The smallest alpha a target is given (glTF: roughness 0.03).
constexpr double kMinAlpha = 1e-3;

// One pixel of a picture of the sphere: its cosines under one light.
// The cosines, and the vectors (Blender's diffuse needs l.v).
struct Pixel {
  ShadingCosines<double> c;
  Eigen::Vector3d n, l, v;
};

Pixel MakePixel(const Eigen::Vector3d& n,
                const Eigen::Vector3d& l,
                const Eigen::Vector3d& v = Eigen::Vector3d(0, 0, 1)) {
  return {ComputeShadingCosines<double>(n, l, v), n, l, v};
}

// Pixel centres of an orthographic sphere of `radius` pixels (camera frame,
// v = +z), under each light, where the light reaches (elsewhere both models
// are 0).
std::vector<Pixel> SpherePixels(const std::vector<Eigen::Vector3d>& lights, double radius) {
  std::vector<Pixel> out;
  const int r = int(std::ceil(radius));
  for (const Eigen::Vector3d& light : lights) {
    const Eigen::Vector3d l = light.normalized();
    for (int row = -r; row < r; ++row) {
      for (int col = -r; col < r; ++col) {
        const double x = (col + 0.5) / radius, y = (row + 0.5) / radius, z2 = 1 - x * x - y * y;
        if (z2 <= 0) continue;
        const Eigen::Vector3d n(x, y, std::sqrt(z2));
        if (n.dot(l) <= 0) continue;
        out.push_back(MakePixel(n, l));
      }
    }
  }
  return out;
}

// Every `step`-th light, at most `count` of them (the fit's picture set; the
// stated mismatch takes them all).
std::vector<Eigen::Vector3d> SpreadLights(const std::vector<Eigen::Vector3d>& lights,
                                          size_t count) {
  if (lights.size() <= count) return lights;
  std::vector<Eigen::Vector3d> out;
  for (size_t i = 0; i < count; ++i) out.push_back(lights[i * lights.size() / count]);
  return out;
}

Eigen::Vector3d CtfitPixel(const Material& material, const Pixel& pixel) {
  const ShadingCosines<double>& c = pixel.c;
  // I = kd b_diffuse + ks b_specular for unit light (Cook-Torrance: kd (n.l)
  // + ks S): that is f (n.l) already.
  const ShadingTerms terms = MaterialTerms(material, c);
  return material.kd * terms.diffuse + terms.specular;
}

// Normalize's least automatic scale for a material.
double NaturalScale(const Material& material) {
  return material.model == ModelKind::kGltfPbr && material.ks.x() > 0 ? material.ks.x() : 1.0;
}

// The exact constant factors of a material, x = (alpha, k, b): Cook-Torrance
// alpha = m, k = 4 pi ks, b = 1 (albedo pi kd); a gltf-pbr material alpha =
// roughness^2, k = its light scale E, b = 1 (albedo pi kd = E baseColor), which
// for the glTF target is the material itself.
std::array<double, 3> ExactFactors(const Material& material) {
  if (material.model == ModelKind::kGltfPbr)
    return {std::clamp(GltfAlpha(material.m), kMinAlpha, 1.0), material.ks.x(), 1.0};
  // cook-torrance-2: its core's alpha with the whole ks (no single lobe is
  // exact; the fitted conversion does better wherever it can).
  return {std::clamp(material.m, kMinAlpha, 1.0), 4.0 * M_PI * material.ks_luminance(), 1.0};
}

Eigen::Vector3d TargetPixel(const TargetParameters& p, const Pixel& pixel) {
  if (p.model == TargetModel::kBlenderPrincipled) {
    // Blender 3.4's own formulas (blender_principled.h); the specular weight
    // k scales F0: Specular = k F0 / 0.08.
    BlenderPrincipledInputs in;
    in.base_color = p.metallic ? Eigen::Vector3d(p.specular * p.f0 * p.specular_tint) : p.albedo;
    in.roughness = std::sqrt(p.alpha);
    in.specular = (p.metallic ? 1.0 : p.specular) * p.f0 / 0.08;
    in.metallic = p.metallic ? 1.0 : 0.0;
    in.specular_tint = 0.0;
    if (p.metallic) return BlenderPrincipledSpecular(in, pixel.n, pixel.l, pixel.v);
    return BlenderPrincipledDiffuse(in, pixel.n, pixel.l, pixel.v) +
           BlenderPrincipledSpecular(in, pixel.n, pixel.l, pixel.v).cwiseProduct(p.specular_tint);
  }
  const ShadingCosines<double>& c = pixel.c;
  const double nl = c.n_dot_l, nv = c.n_dot_v, nh = c.n_dot_h, vh = std::max(0.0, c.v_dot_h);
  if (nl <= 0 || nv <= 0) return Eigen::Vector3d::Zero();
  double specular = 0.0, diffuse_weight = 1.0;
  switch (p.model) {
    case TargetModel::kGltf: {
      // glTF 2.0 Appendix B (height-correlated Smith V) with
      // KHR_materials_specular: specularFactor s scales the layer,
      // specularColorFactor c scales F0 (clamped to 1):
      // f = (1 - s max(F)) base/pi + s F D V.
      const double s = std::min(p.specular, 1.0), color = std::max(p.specular, 1.0);
      const double f = SchlickFresnel(std::min(p.f0 * color, 1.0), vh);
      specular = s * f * GgxD(nh, p.alpha) * SmithGgxVisibilityHeightCorrelated(nl, nv, p.alpha);
      diffuse_weight = 1.0 - s * f;
      break;
    }
    case TargetModel::kStandardSurface: {
      const double f = FresnelDielectric(vh, p.ior);
      specular = p.specular * f * GgxD(nh, p.alpha) * SmithGgxVisibility(nl, nv, p.alpha);
      diffuse_weight = 1.0 - std::min(1.0, p.specular * f);
      break;
    }
    case TargetModel::kBlenderPrincipled:
      break;  // above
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

// The largest input a target takes from p: albedo, or its specular input
// (the layer weight; Blender's F0 k, its cspec0, which saturates at 1).
double PeakInput(const TargetParameters& p) {
  const double specular =
      p.model == TargetModel::kBlenderPrincipled ? p.specular * p.f0 : p.specular;
  const double layer = (specular * p.specular_tint).maxCoeff();
  return p.metallic ? layer : std::max(p.albedo.maxCoeff(), layer);  // a metal has no albedo input
}

// Divides albedo and specular weight by one scale: the user's (hand_scale >
// 0), else the automatic one (the largest input, if above 1). While fitting
// a by-hand scale too small is raised to the peak, so the target's formulas
// stay those of in-range inputs; ConvertMaterial refuses it afterwards.
// The automatic scale is at least `natural`: 1 for Cook-Torrance (values in
// range are written as fitted), the light scale E for gltf-pbr (whose
// specularFactor is 1 by construction: under a light E its file is the
// material itself).
void Normalize(double hand_scale, double natural, TargetParameters* p) {
  const double peak = PeakInput(*p);
  p->scale_by_hand = hand_scale > 0;
  p->scale = p->scale_by_hand ? std::max(hand_scale, peak) : std::max(natural, peak);
  p->albedo /= p->scale;
  p->specular /= p->scale;
}

// The by-hand scale must leave every input at most 1.
void CheckHandScale(double hand_scale, const TargetParameters& unscaled) {
  const double peak = PeakInput(unscaled);
  if (hand_scale <= 0 || peak <= hand_scale * (1 + 1e-9)) return;
  char message[200];
  std::snprintf(message,
                sizeof(message),
                "--albedo-scale %.6g leaves the %s at %.4g, above 1: the smallest scale that "
                "fits is %.6g",
                hand_scale,
                unscaled.albedo.maxCoeff() >= peak ? "albedo" : "specular weight",
                peak / hand_scale,
                peak);
  throw std::invalid_argument(message);
}

// Pixels of the sphere's pictures: ctfit's, and the target's at the
// parameters x = (alpha, specular k, albedo factor b), brought into range
// as the file will be (Normalize) and rendered at the scale; alpha fixed
// (= m) for roughplastic.
struct PictureResidual {
  const Material* material;
  TargetModel model;
  double hand_scale;
  bool metal;  // per-channel ks: Blender's Metallic path (TargetParameters::metallic)
  std::vector<Pixel> pixels;
  std::vector<Eigen::Vector3d> reference;  // ctfit's value per pixel
  double scale = 1.0;                      // 1 / RMS of the reference

  bool operator()(const double* x, double* residuals) const {
    TargetParameters p = Parameters(x);
    Normalize(hand_scale, NaturalScale(*material), &p);
    for (size_t i = 0; i < pixels.size(); ++i) {
      const Eigen::Vector3d d = TargetPixel(p, pixels[i]) * p.scale - reference[i];
      for (int c = 0; c < 3; ++c) residuals[3 * i + c] = d[c] * scale;
    }
    return true;
  }

  TargetParameters Parameters(const double* x) const {
    TargetParameters p;
    p.model = model;
    p.ior = material->eta;
    p.f0 = FresnelNormalIncidence(material->eta);
    p.alpha = model == TargetModel::kRoughPlastic ? ExactFactors(*material)[0] : x[0];
    p.specular = x[1];
    p.albedo = x[2] * M_PI * material->kd;
    p.metallic = model == TargetModel::kBlenderPrincipled && metal;
    return p;
  }
};

// The fit's pictures: at most 8 lights, 20-pixel spheres (about 1,000
// pixels each). The stated mismatch: every light, 64-pixel spheres, smaller
// beyond five lights so that all of them hold about 64,000 pixels (24
// lights: 29-pixel spheres; bench/export_bench).
constexpr size_t kFitLights = 8;
constexpr double kFitRadius = 20.0;
constexpr double kMismatchRadius = 64.0;
constexpr double kMismatchPixels = 5 * M_PI * kMismatchRadius * kMismatchRadius;

double MismatchRadius(size_t lights) {
  return std::min(kMismatchRadius, std::sqrt(kMismatchPixels / (M_PI * double(lights))));
}

// x = (alpha, k, b) fitted to the pictures, from the exact factors.
void FitPictures(const Material& material,
                 TargetModel target,
                 const ConversionOptions& options,
                 const std::vector<Eigen::Vector3d>& lights,
                 bool metal,
                 double x[3]) {
  auto* functor = new PictureResidual{&material, target, options.scale, metal, {}, {}, 1.0};
  functor->pixels = SpherePixels(SpreadLights(lights, kFitLights), kFitRadius);
  double sum2 = 0.0;
  for (const Pixel& c : functor->pixels) {
    functor->reference.push_back(CtfitPixel(material, c));
    sum2 += functor->reference.back().squaredNorm();
  }
  if (functor->pixels.empty() || sum2 <= 0) {
    delete functor;
    return;
  }
  functor->scale = 1.0 / std::sqrt(sum2 / double(3 * functor->pixels.size()));
  ceres::Problem problem;
  problem.AddResidualBlock(
      new ceres::NumericDiffCostFunction<PictureResidual, ceres::CENTRAL, ceres::DYNAMIC, 3>(
          functor, ceres::TAKE_OWNERSHIP, int(3 * functor->pixels.size())),
      nullptr,
      x);
  problem.SetParameterLowerBound(x, 0, kMinAlpha);
  problem.SetParameterUpperBound(x, 0, 1.0);
  problem.SetParameterLowerBound(x, 1, 0.0);
  problem.SetParameterLowerBound(x, 2, 0.0);
  if (target == TargetModel::kRoughPlastic)
    problem.SetManifold(x, new ceres::SubsetManifold(3, {0}));
  // Blender's Metallic path has no albedo: hold its factor.
  if (target == TargetModel::kBlenderPrincipled && metal)
    problem.SetManifold(x, new ceres::SubsetManifold(3, {2}));
  ceres::Solver::Options solver;
  solver.linear_solver_type = ceres::DENSE_QR;
  solver.max_num_iterations = 100;
  solver.logging_type = ceres::SILENT;
  solver.num_threads = 1;
  ceres::Solver::Summary summary;
  if (material.ks_luminance() > 0 || target != TargetModel::kRoughPlastic)
    ceres::Solve(solver, &problem, &summary);
}

}  // namespace

const char* TargetModelName(TargetModel t) {
  static constexpr EnumName<TargetModel> kNames[] = {
      {TargetModel::kGltf, "gltf-pbr-metallic-roughness (GGX, Smith, Schlick)"},
      {TargetModel::kStandardSurface, "standard-surface (GGX, Smith, exact dielectric Fresnel)"},
      {TargetModel::kRoughPlastic,
       "mitsuba-roughplastic (Beckmann, Smith, exact dielectric Fresnel)"},
      {TargetModel::kBlenderPrincipled,
       "blender-3.4-principled (Burley diffuse, GGX, separable Smith, Fresnel from Specular)"},
  };
  return NameOf(t, kNames);
}

std::vector<Eigen::Vector3d> DefaultConversionLights() {
  const double s = std::sin(35.0 * M_PI / 180), c = std::cos(35.0 * M_PI / 180);
  return {{0, 0, 1}, {s, 0, c}, {-s, 0, c}, {0, s, c}, {0, -s, c}};
}

Eigen::Vector3d CtfitReflectance(const Material& material,
                                 const Eigen::Vector3d& l,
                                 const Eigen::Vector3d& v) {
  if (l.z() <= 0 || v.z() <= 0) return Eigen::Vector3d::Zero();
  return CtfitPixel(material, MakePixel(Eigen::Vector3d(0, 0, 1), l, v));
}

Eigen::Vector3d TargetReflectance(const TargetParameters& p,
                                  const Eigen::Vector3d& l,
                                  const Eigen::Vector3d& v) {
  if (l.z() <= 0 || v.z() <= 0) return Eigen::Vector3d::Zero();
  return TargetPixel(p, MakePixel(Eigen::Vector3d(0, 0, 1), l, v));
}

TargetParameters ConvertMaterial(const Material& colored,
                                 TargetModel target,
                                 const ConversionOptions& options) {
  colored.Check();
  const std::vector<Eigen::Vector3d> lights =
      options.lights.empty() ? DefaultConversionLights() : options.lights;
  // The targets' specular layers are scalar: fit them to the material with
  // ks at its luminance, then tint each channel (TargetParameters).
  Material material = colored;
  if (colored.colored_specular) material.SetScalarKs(colored.ks_luminance());
  const PictureResidual parameters{
      &material, target, options.scale, colored.colored_specular, {}, {}, 1.0};
  // The exact constant factors: the start, and the floor. A gltf-pbr
  // material is the glTF target's own: nothing to fit.
  const std::array<double, 3> exact = ExactFactors(material);
  double x[3] = {exact[0], exact[1], exact[2]};
  if (!(material.model == ModelKind::kGltfPbr && target == TargetModel::kGltf))
    FitPictures(material, target, options, lights, colored.colored_specular, x);

  auto finish = [&](const double* values) {
    TargetParameters p = parameters.Parameters(values);
    p.roughness = target == TargetModel::kRoughPlastic ? p.alpha : std::sqrt(p.alpha);
    if (colored.colored_specular && material.ks.x() > 0)
      p.specular_tint = colored.ks / material.ks.x();
    CheckHandScale(options.scale, p);
    Normalize(options.scale, NaturalScale(material), &p);
    p.mismatch = MeasureMismatch(colored, p, lights, MismatchRadius(lights.size()));
    p.mismatch_lights = int(lights.size());
    p.exact_albedo_factor = M_PI;
    p.exact_specular_factor = material.model == ModelKind::kGltfPbr ? 1.0 : 4.0 * M_PI;
    return p;
  };
  TargetParameters fitted = finish(x);
  const TargetParameters plain = finish(exact.data());
  fitted.exact_mismatch = plain.mismatch;
  if (plain.mismatch < fitted.mismatch) {
    fitted = plain;
    fitted.exact_mismatch = plain.mismatch;
    fitted.exact_factors_kept = true;
  }
  return fitted;
}

double MeasureMismatch(const Material& material,
                       const TargetParameters& p,
                       const std::vector<Eigen::Vector3d>& lights,
                       double radius) {
  double diff2 = 0.0, ref2 = 0.0;
  for (const Pixel& c : SpherePixels(lights, radius)) {
    const Eigen::Vector3d ctfit = CtfitPixel(material, c);
    diff2 += (TargetPixel(p, c) * p.scale - ctfit).squaredNorm();
    ref2 += ctfit.squaredNorm();
  }
  return ref2 > 0 ? std::sqrt(diff2 / ref2) : 0.0;
}

}  // namespace ctfit
