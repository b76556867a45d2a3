// Render-then-fit round trips: the fit must recover the parameters it was
// rendered with, from its own initialization and from a deliberately wrong start.
#include <gtest/gtest.h>

#include "../support/test_scenes.h"
#include "ctfit/fit/fit_material.h"
#include "ctfit/material/conventions.h"

namespace ctfit {
namespace {

struct Case {
  Material truth;
  Eigen::Vector3d light;
};

// Renders sample pixel centres, and their lights are exact: the round trips
// test the model and the optimiser, so no light uncertainty is assumed (it
// would, rightly, leave eta undetermined for one light; Verdicts tests that).
FitOptions CentreSampled() {
  FitOptions options;
  options.selection.footprint_samples = 1;
  options.light_sigma_deg = 0.0;
  return options;
}

std::string Describe(const Case& c) {
  std::ostringstream s;
  s << "m=" << c.truth.m << " eta=" << c.truth.eta << " ks=" << c.truth.ks.x() << " kd=("
    << c.truth.kd.transpose() << ") light=(" << c.light.transpose() << ") "
    << FresnelAngleName(c.truth.fresnel_angle);
  return s.str();
}

// A grid of materials over the ranges the issue names, several lights, both
// Fresnel variants.
std::vector<Case> MaterialGrid() {
  const double ms[] = {0.05, 0.1, 0.2, 0.4, 0.8};
  const double etas[] = {1.2, 1.5, 2.5, 4.0, 10.0};
  const double kss[] = {0.05, 0.3, 1.0, 0.6, 0.15};
  const Eigen::Vector3d kds[] = {
      {0.05, 0.1, 0.2}, {0.5, 0.3, 0.2}, {1.0, 0.8, 0.6}, {0.2, 0.6, 0.3}};
  const Eigen::Vector3d lights[] = {
      {0.3, 0.4, 1.0}, {-0.5, 0.2, 1.0}, {0.0, 0.0, 1.0}, {0.6, -0.5, 0.8}};
  std::vector<Case> cases;
  int k = 0;
  for (int i = 0; i < 5; ++i) {
    for (int j = 0; j < 5; ++j, ++k) {
      const FresnelAngle angle = k % 3 == 2 ? FresnelAngle::kHalf : FresnelAngle::kIncidence;
      // A weak specular on a metal-like index (eta 10, ks 0.05) does not fix
      // eta to 1e-4 in a float32 image of this size (measured: 2e-3, at an
      // rmse of 1e-8, the storage precision): give eta = 10 a visible ks.
      const double ks = j == 4 ? std::max(0.3, kss[(i + j) % 5]) : kss[(i + j) % 5];
      cases.push_back(
          {testing::MakeMaterial(
               ms[i], etas[j], ks, kds[k % 4], {0.01 * (k % 3), 0.02, 0.005 * (k % 5)}, angle),
           // Frontal light with eta = 10 has two exact roots in
           // eta (RoundTrip.HighIndexUnderFrontalLightHasTwoEtaRoots).
           j == 4 && lights[(k + i) % 4].head<2>().isZero() ? lights[1] : lights[(k + i) % 4]});
    }
  }
  return cases;
}

// Renders sample pixel centres and fits predict them: these round trips test
// the model and the optimiser exactly. Pixel footprints have their own tests.
RenderOptions SceneFor(const Case& c, int size = 192) {
  RenderOptions o;
  o.supersamples = 1;
  o.width = o.height = size;
  o.circle = {size / 2.0 + 0.3, size / 2.0 - 0.2, 0.4 * size};
  o.light = c.light;
  return o;
}

void ExpectRelative(
    double got, double want, double tolerance, const std::string& what, const std::string& where) {
  EXPECT_LE(std::abs(got - want), tolerance * std::abs(want) + 1e-12)
      << what << " = " << got << ", truth " << want << " for " << where;
}

TEST(RoundTrip, NoiselessExrRecoversEveryParameterForAGridOfMaterials) {
  int index = 0;
  for (const Case& c : MaterialGrid()) {
    const std::string where = Describe(c);
    const Observation obs = testing::RenderThroughFile(
        c.truth, SceneFor(c), testing::TempPath("grid" + std::to_string(index++) + ".exr"));
    FitOptions options = CentreSampled();
    options.fresnel_angle = c.truth.fresnel_angle;
    // With one light and c = v.h, F is one constant over the sphere: only ks*F
    // is identifiable, so hold eta (issue 2).
    if (c.truth.fresnel_angle == FresnelAngle::kHalf) options.fixed[kParamEta] = c.truth.eta;
    const FitResult r = FitMaterial({obs}, options);
    ASSERT_TRUE(r.usable) << where;
    const MaterialVector got = r.material.ToVector(), want = c.truth.ToVector();
    for (int i = 0; i < kNumMaterialParameters; ++i) {
      // ambient may be 0: compare it absolutely at the same scale.
      if (i >= kParamAmbientR) {
        EXPECT_NEAR(got[i], want[i], 1e-5) << MaterialParameterName(i) << " for " << where;
      } else {
        ExpectRelative(got[i], want[i], 1e-4, MaterialParameterName(i), where);
      }
    }
    EXPECT_LT(r.rmse, 1e-6) << where;
  }
}

TEST(RoundTrip, RecoversTheTruthFromADeliberatelyWrongStart) {
  const Case c{testing::MakeMaterial(0.15, 1.7, 0.5, {0.6, 0.4, 0.2}), {0.3, 0.4, 1.0}};
  const Observation obs =
      testing::RenderThroughFile(c.truth, SceneFor(c, 160), testing::TempPath("wrong.exr"));
  FitOptions options = CentreSampled();
  // Every parameter off: m twice the truth, eta and ks off by 30-60%, kd grey.
  options.initial = testing::MakeMaterial(0.3, 2.4, 0.2, {0.3, 0.3, 0.3}, {0.05, 0.05, 0.05});
  const FitResult r = FitMaterial({obs}, options);
  ASSERT_TRUE(r.usable);
  ExpectRelative(r.material.m, 0.15, 1e-4, "m", "wrong start");
  ExpectRelative(r.material.eta, 1.7, 1e-4, "eta", "wrong start");
  ExpectRelative(r.material.ks.x(), 0.5, 1e-4, "ks", "wrong start");
  ExpectRelative(r.material.kd.x(), 0.6, 1e-4, "kd_r", "wrong start");
}

TEST(RoundTrip, NoisySrgb8RecoversRoughnessDiffuseAndSpecular) {
  const double sigma = 0.005;
  int trial = 0;
  for (const Case& c :
       {Case{testing::MakeMaterial(0.3, 1.8, 0.4, {0.5, 0.3, 0.2}), {0.3, 0.4, 1.0}},
        Case{testing::MakeMaterial(0.1, 1.5, 0.3, {0.2, 0.4, 0.6}), {-0.4, 0.3, 1.0}},
        Case{testing::MakeMaterial(0.5, 2.5, 0.8, {0.6, 0.6, 0.6}), {0.0, 0.0, 1.0}}}) {
    RenderOptions o = SceneFor(c, 256);
    o.noise_sigma = sigma;
    o.seed = 11 + trial;
    const Observation obs = testing::RenderThroughFile(
        c.truth, o, testing::TempPath("noisy" + std::to_string(trial++) + ".png"));
    ASSERT_EQ(obs.image->decoded_as, Colorspace::kSrgb);
    const std::string where = Describe(c);
    // With one light, eta and ks trade off almost perfectly (correlation
    // -0.99999 here; the highlight sits where n.l = v.h for every pixel), so
    // at this noise ks alone is known to about 30% (its sigma says so): with
    // eta free only m and kd are held to the bounds; with eta held,
    // ks must come within 10% too.
    const FitResult free = FitMaterial({obs}, CentreSampled());
    ASSERT_TRUE(free.usable);
    ExpectRelative(free.material.m, c.truth.m, 0.03, "m (eta free)", where);
    for (int ch = 0; ch < 3; ++ch)
      ExpectRelative(free.material.kd[ch], c.truth.kd[ch], 0.02, "kd (eta free)", where);
    FitOptions held = CentreSampled();
    held.fixed[kParamEta] = c.truth.eta;
    const FitResult r = FitMaterial({obs}, held);
    ASSERT_TRUE(r.usable);
    ExpectRelative(r.material.m, c.truth.m, 0.03, "m", where);
    ExpectRelative(r.material.ks.x(), c.truth.ks.x(), 0.10, "ks", where);
    for (int ch = 0; ch < 3; ++ch)
      ExpectRelative(r.material.kd[ch], c.truth.kd[ch], 0.02, "kd", where);
    EXPECT_TRUE(r.covariance_ok) << where;
    EXPECT_GT(r.sigma[kParamM], 0.0);
  }
}

TEST(RoundTrip, WarnsThatEtaIsUndeterminedForOneLightWithHalfFresnel) {
  const Case c{
      testing::MakeMaterial(0.2, 1.6, 0.5, {0.3, 0.3, 0.3}, {0, 0, 0}, FresnelAngle::kHalf),
      {0.3, 0.2, 1.0}};
  const Observation obs =
      testing::RenderThroughFile(c.truth, SceneFor(c), testing::TempPath("half.exr"));
  FitOptions options = CentreSampled();
  options.fresnel_angle = FresnelAngle::kHalf;
  // By default eta is found undetermined and held at its prior...
  const FitResult held = FitMaterial({obs}, options);
  EXPECT_EQ(held.status[kParamEta], ParameterStatus::kPrior);
  EXPECT_EQ(held.status[kParamKs], ParameterStatus::kConditional);
  EXPECT_DOUBLE_EQ(held.material.eta, options.eta_prior);
  EXPECT_NEAR(
      held.specular_reflectance.x(),
      c.truth.ks.x() *
          FresnelDielectric((c.light.normalized() + kViewDirection).normalized().z(), c.truth.eta),
      1e-4 * c.truth.ks.x());
  // ...and forced free, the fit says it is not determined.
  options.free_eta = true;
  const FitResult r = FitMaterial({obs}, options);
  EXPECT_EQ(r.status[kParamEta], ParameterStatus::kFitted);
  bool warned = false;
  for (const auto& w : r.warnings)
    warned = warned || w.find("eta is not determined") != std::string::npos;
  EXPECT_TRUE(warned);
  // ks * F is what the data fix.
  EXPECT_NEAR(
      r.material.ks.x() *
          FresnelDielectric(
              obs.light.normalized().dot((obs.light.normalized() + kViewDirection).normalized()),
              r.material.eta),
      c.truth.ks.x() * FresnelDielectric(c.light.normalized().dot(
                                             (c.light.normalized() + kViewDirection).normalized()),
                                         c.truth.eta),
      1e-4 * c.truth.ks.x());
}

// A limit of the model, not of the fitter: with the light at the camera, the
// highlight sits at normal incidence, where only the slope of F(c)/F(1) near
// c = 1 is measured. That slope is not monotone in eta above the Brewster
// regime (fresnel_test.cc), so two indices fit a noiseless image equally well.
TEST(RoundTrip, HighIndexUnderFrontalLightHasTwoEtaRoots) {
  const Case c{testing::MakeMaterial(0.1, 10.0, 0.3, {0.5, 0.3, 0.2}), {0.0, 0.0, 1.0}};
  const Observation obs =
      testing::RenderThroughFile(c.truth, SceneFor(c), testing::TempPath("roots.exr"));
  auto rmse_at = [&](double eta) {
    FitOptions options = CentreSampled();
    options.fixed[kParamEta] = eta;
    return FitMaterial({obs}, options).rmse;
  };
  const double at_truth = rmse_at(10.0), at_other_root = rmse_at(6.116), between = rmse_at(8.0);
  EXPECT_LT(at_truth, 1e-7);
  EXPECT_LT(at_other_root, 1.1 * at_truth + 1e-8);
  EXPECT_GT(between, 2.0 * at_truth);
}

TEST(RoundTrip, HoldsFixedParametersExactly) {
  const Case c{testing::MakeMaterial(0.2, 1.6, 0.5, {0.3, 0.3, 0.3}), {0.3, 0.2, 1.0}};
  const Observation obs =
      testing::RenderThroughFile(c.truth, SceneFor(c), testing::TempPath("fixed.exr"));
  FitOptions options = CentreSampled();
  options.fixed[kParamEta] = 1.9;
  options.fixed[kParamKdG] = 0.3;
  const FitResult r = FitMaterial({obs}, options);
  EXPECT_EQ(r.material.eta, 1.9);
  EXPECT_EQ(r.material.kd.y(), 0.3);
  EXPECT_EQ(r.fixed, (std::vector<int>{kParamEta, kParamKdG}));
  EXPECT_EQ(r.sigma[kParamEta], 0.0);
}

// Issue 4's case: a camera-like render (4 x 4 samples per pixel) of a sharp
// highlight on a 102 px sphere. Centre samples bias the fit (the SciPy peer
// measured ks 14% and eta 2% off); the footprint mean must not.
TEST(PixelFootprint, SupersampledRenderOfASharpHighlightFitsBackWithinOnePercent) {
  const Case c{testing::MakeMaterial(0.08, 1.4, 0.3, {0.5, 0.35, 0.25}, {0.01, 0.01, 0.01}),
               {0.3, 0.4, 1.0}};
  RenderOptions o;
  o.width = o.height = 256;
  o.circle = {128.2, 127.7, 102.0};
  o.light = c.light;
  o.supersamples = 4;
  const Observation obs =
      testing::RenderThroughFile(c.truth, o, testing::TempPath("footprint.exr"));
  FitOptions exact_light;  // footprints on, as by default
  exact_light.light_sigma_deg = 0.0;
  const FitResult integrated = FitMaterial({obs}, exact_light);
  ASSERT_TRUE(integrated.usable);
  EXPECT_GT(integrated.footprint_pixels, 100u);
  const std::string where = Describe(c);
  for (int i : {int(kParamM),
                int(kParamEta),
                int(kParamKs),
                int(kParamKdR),
                int(kParamKdG),
                int(kParamKdB)}) {
    ExpectRelative(integrated.material.ToVector()[i],
                   c.truth.ToVector()[i],
                   0.01,
                   MaterialParameterName(i),
                   where);
  }
  // The bias the footprint removes is real: centre samples miss by more.
  const FitResult centre = FitMaterial({obs}, CentreSampled());
  EXPECT_GT(std::abs(centre.material.ks.x() / c.truth.ks.x() - 1), 0.02);
  std::printf(
      "footprint: ks %.4f (centre samples %.4f), eta %.4f (%.4f); truth 0.3, 1.4; %zu pixels "
      "integrated\n",
      integrated.material.ks.x(),
      centre.material.ks.x(),
      integrated.material.eta,
      centre.material.eta,
      integrated.footprint_pixels);
}

TEST(Fit, RefusesAnImageWithoutUsablePixels) {
  Observation obs;
  obs.image = std::make_shared<Image>(16, 16);
  obs.sphere = {100, 100, 5};  // outside the image
  obs.light = {0, 0, 1};
  obs.label = "empty";
  EXPECT_THROW(FitMaterial({obs}, {}), std::invalid_argument);
}

}  // namespace
}  // namespace ctfit

namespace ctfit {
namespace {

bool HasWarning(const FitResult& r, const std::string& words) {
  for (const std::string& w : r.warnings) {
    if (w.find(words) != std::string::npos) return true;
  }
  return false;
}

TEST(Warnings, SphereTooSmallForItsRoughness) {
  const Material sharp = testing::MakeMaterial(0.03, 1.5, 0.5, {0.5, 0.3, 0.2});
  RenderOptions small;
  small.width = small.height = 64;
  small.circle = {32.2, 31.7, 25};
  small.light = {0.3, 0.4, 1.0};
  const FitResult r = FitMaterial({testing::RenderObservation(sharp, small)}, FitOptions{});
  EXPECT_LT(r.highlight_width_px, 4.0);
  EXPECT_TRUE(HasWarning(r, "photograph a larger sphere")) << ::testing::PrintToString(r.warnings);
  // The same material on a sphere ten times larger is fine.
  RenderOptions large = small;
  large.width = large.height = 600;
  large.circle = {300.2, 299.7, 250};
  const FitResult big = FitMaterial({testing::RenderObservation(sharp, large)}, FitOptions{});
  EXPECT_GT(big.highlight_width_px, 10.0);
  EXPECT_FALSE(HasWarning(big, "photograph a larger sphere"))
      << ::testing::PrintToString(big.warnings);
}

TEST(Warnings, HighlightMostlySaturated) {
  const Material glossy = testing::MakeMaterial(0.1, 1.5, 1.0, {0.3, 0.3, 0.3});
  RenderOptions o;
  o.width = o.height = 160;
  o.circle = {80.2, 79.7, 64};
  o.light = {0.3, 0.4, 1.0};
  Observation obs = testing::RenderObservation(glossy, o);
  auto clipped = std::make_shared<Image>(*obs.image);
  for (size_t i = 0; i < clipped->saturated.size(); ++i) {
    float* p = &clipped->rgb[3 * i];
    if (std::max({p[0], p[1], p[2]}) >= 0.5f) {
      p[0] = p[1] = p[2] = 0.5f;  // an exposure that clips at 0.5
      clipped->saturated[i] = 1;
    }
  }
  obs.image = clipped;
  const FitResult r = FitMaterial({obs}, FitOptions{});
  EXPECT_GT(r.highlight_saturated * 2, r.highlight_pixels);
  EXPECT_TRUE(HasWarning(r, "lower the exposure")) << ::testing::PrintToString(r.warnings);
}

}  // namespace
}  // namespace ctfit

namespace ctfit {
namespace {

// "held at 0" is a finding only when the pixels would take the parameter
// below 0 by more than its noise: a render without ambient, with noise, does
// not raise it; the same render with its black level 0.02 too low does.
TEST(Warnings, AmbientHeldAtZeroOnlyWhenThePixelsWantItNegative) {
  const Material truth = testing::MakeMaterial(0.2, 1.6, 0.4, {0.5, 0.3, 0.2}, {0.0, 0.0, 0.0});
  RenderOptions o = testing::CentreSampledScene({0.3, 0.4, 1.0}, 160);
  o.noise_sigma = 0.003;
  o.seed = 4;
  Observation obs = testing::RenderObservation(truth, o);
  FitOptions options;
  options.selection.footprint_samples = 1;
  options.light_sigma_deg = 0.0;
  const FitResult clean = FitMaterial({obs}, options);
  EXPECT_FALSE(HasWarning(clean, "is held at 0")) << ::testing::PrintToString(clean.warnings);
  // (It was held: the noise put some channels' start at 0, measured.)
  EXPECT_EQ(clean.material.ambient.minCoeff(), 0.0);
  auto dark = std::make_shared<Image>(*obs.image);
  for (float& v : dark->rgb) v -= 0.02f;
  obs.image = dark;
  const FitResult offset = FitMaterial({obs}, options);
  // One line for the parameter, not one per channel.
  int lines = 0;
  for (const std::string& w : offset.warnings) lines += w.find("is held at 0") != std::string::npos;
  EXPECT_EQ(lines, 1) << ::testing::PrintToString(offset.warnings);
  EXPECT_TRUE(HasWarning(offset, "ambient is held at 0"))
      << ::testing::PrintToString(offset.warnings);
  EXPECT_EQ(offset.status[kParamAmbientR], ParameterStatus::kBound);
  EXPECT_EQ(offset.material.ambient.x(), 0.0);
}

}  // namespace
}  // namespace ctfit
