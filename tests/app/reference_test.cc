// --reference: a grey ball of known albedo beside the measured sphere makes
// its kd, ks and ambient absolute. Renders of both under a coloured light of
// unknown strength, fitted back: the absolute material, the light, the
// sigmas' reference part, their coverage in seeded trials, and the errors.
#include "ctfit/app/reference.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "../support/test_scenes.h"
#include "ctfit/app/errors.h"
#include "ctfit/app/fit_job.h"
#include "ctfit/detect/sphere_detector.h"
#include "ctfit/render/render_sphere.h"

namespace ctfit {
namespace {

const Eigen::Vector3d kLightDir(-0.3, 0.4, 1.0);

// The pictures' light: irradiance times gain per channel, unknown to the fit.
const Eigen::Vector3d kLight(2.0, 1.6, 1.2);

struct Scene {
  int width = 320, height = 160;
  Circle target{80.3, 80.2, 64.0};
  Circle reference{240.4, 79.7, 56.0};
  double noise = 0.0;
  uint64_t seed = 1;
  int supersamples = 4;
};

// An absolute material: albedo pi kd below 1, specular layer 4 pi ks below 1.
Material AbsoluteTruth() {
  return testing::MakeMaterial(0.2, 1.5, 0.06, {0.25, 0.15, 0.05}, {0.01, 0.01, 0.01});
}

// The measured sphere on the left, a matte ball of `albedo` on the right.
Capture TwoSpheres(const Material& truth, double albedo, const Scene& s) {
  RenderOptions o;
  o.width = s.width;
  o.height = s.height;
  o.light = kLightDir;
  o.noise_sigma = s.noise;
  o.supersamples = s.supersamples;
  o.circle = s.target;
  o.seed = s.seed;
  const Image left = RenderSphere(testing::UnderLight(truth, kLight), o);
  o.circle = s.reference;
  o.seed = s.seed + 1000;
  const Material grey =
      testing::MakeMaterial(0.3, 1.5, 0.0, Eigen::Vector3d::Constant(albedo / M_PI), {0, 0, 0});
  const Image right = RenderSphere(testing::UnderLight(grey, kLight), o);
  Capture capture;
  capture.labels = {"two_spheres"};
  capture.images = {std::make_shared<Image>(testing::SideBySide(left, right, s.width / 2))};
  capture.lights = {kLightDir};
  return capture;
}

std::string CircleArg(const Circle& c) {
  return std::to_string(c.cx_px) + "," + std::to_string(c.cy_px) + "," +
         std::to_string(c.radius_px);
}

FitJobOptions Job(const Scene& s, const std::string& reference) {
  FitJobOptions job;
  job.reference = reference;
  job.circle = CircleArg(s.target);
  job.threads = 1;
  if (s.supersamples == 1) job.pixel_footprint = "point";
  return job;
}

TEST(Reference, ParsesTheSphereAndItsAlbedo) {
  const ReferenceSpec grey = ParseReference("2=0.18");
  EXPECT_EQ(grey.sphere, 2);
  EXPECT_FALSE(grey.circle);
  EXPECT_EQ(grey.albedo, Eigen::Vector3d::Constant(0.18));
  const ReferenceSpec tinted = ParseReference("240.5,80,56=0.9,0.85,0.8");
  EXPECT_EQ(tinted.sphere, 0);
  ASSERT_TRUE(tinted.circle);
  EXPECT_DOUBLE_EQ(tinted.circle->cx_px, 240.5);
  EXPECT_DOUBLE_EQ(tinted.circle->radius_px, 56.0);
  EXPECT_EQ(tinted.albedo, Eigen::Vector3d(0.9, 0.85, 0.8));
  for (const char* bad : {"2",
                          "=0.5",
                          "2=",
                          "0=0.5",
                          "1.5=0.5",
                          "x=0.5",
                          "2=1.5",
                          "2=0",
                          "2=-0.1",
                          "1,2=0.5",
                          "10,10,-3=0.5",
                          "2=0.5,0.5"}) {
    try {
      ParseReference(bad);
      ADD_FAILURE() << "accepted " << bad;
    } catch (const UsageError& e) {
      EXPECT_EQ(std::string(e.what()).rfind("--reference: ", 0), 0u) << e.what();
    }
  }
}

// Noiseless, from the fit's own start: the light and the absolute material
// (hue included) come back, whether the reference is named by its detection
// number or its circle.
TEST(Reference, MakesTheMaterialAbsoluteUnderAColouredLight) {
  Scene s;
  s.supersamples = 1;
  const Material truth = AbsoluteTruth();
  const Capture capture = TwoSpheres(truth, 0.5, s);
  // The reference's number as `ctfit detect` lists the spheres.
  const auto found = DetectSpheres(*capture.images.front());
  ASSERT_EQ(found.size(), 2u);
  const int number = std::abs(found[0].circle.cx_px - s.reference.cx_px) < 1.0 ? 1 : 2;
  // The reference by number or by circle; the measured sphere detected (the
  // one that is not the reference) or given.
  const std::pair<std::string, bool> cases[] = {{std::to_string(number), false},
                                                {CircleArg(s.reference), false},
                                                {CircleArg(s.reference), true}};
  for (const auto& [which, given] : cases) {
    FitJobOptions job = Job(s, which + "=0.5");
    if (!given) job.circle.clear();
    const FitJobResult r = FitCapture(job, capture);
    SCOPED_TRACE(which + (given ? " with --circle" : ""));
    const auto& p = r.json["parameters"];
    const auto& ref = r.json["reference"];
    EXPECT_NEAR(r.json["inputs"][0]["sphere"]["cx"].get<double>(), s.target.cx_px, 0.5);
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(ref["light_intensity"][c].get<double>() / kLight[c], 1.0, 1e-3);
      EXPECT_NEAR(p["kd"][c].get<double>() / truth.kd[c], 1.0, 1e-3) << "kd " << c;
      EXPECT_NEAR(p["ambient"][c].get<double>(), truth.ambient[c], 2e-4) << "ambient " << c;
    }
    EXPECT_NEAR(p["ks"].get<double>() / truth.ks[0], 1.0, 2e-3);
    EXPECT_NEAR(p["m"].get<double>(), truth.m, 1e-3);
    EXPECT_NE(r.json["model"]["conventions"]["light_intensity"].get<std::string>().find("absolute"),
              std::string::npos);
    EXPECT_TRUE(r.json["fit"]["uncertainty_parts"].contains("reference"));
  }
}

// Every weight's sigma gains value x the relative sigma of its channel's
// light (a scalar weight: of the channels' mean); m and eta do not change;
// the correlations stay correlations.
TEST(Reference, AddsTheLightsUncertaintyToEveryWeight) {
  FitResult r;
  r.material = AbsoluteTruth();
  r.covariance_ok = true;
  r.sigma.fill(0.0);
  r.correlation.setIdentity();
  for (int i : {int(kParamM),
                int(kParamKs),
                int(kParamKdR),
                int(kParamKdG),
                int(kParamKdB),
                int(kParamAmbientR),
                int(kParamAmbientG),
                int(kParamAmbientB)})
    r.sigma[size_t(i)] = 1e-3;
  r.correlation(kParamM, kParamKdR) = r.correlation(kParamKdR, kParamM) = 0.5;
  r.correlation(kParamAmbientG, kParamAmbientG) = 0.0;  // held: the fit's convention
  r.sigma[kParamAmbientG] = 0.0;                        // ambient_g held at 0.01
  r.specular_reflectance = Eigen::Vector3d::Constant(0.02);
  r.specular_reflectance_sigma = Eigen::Vector3d::Constant(1e-4);
  ReferenceMeasurement ref;
  ref.log_light_covariance = Eigen::Vector3d(0.01, 0.02, 0.03).cwiseAbs2().asDiagonal();
  const MaterialVector before = r.sigma;
  const MaterialVector part = AddReferenceUncertainty(ref, &r);
  EXPECT_DOUBLE_EQ(part[kParamM], 0.0);
  EXPECT_DOUBLE_EQ(r.sigma[kParamM], before[kParamM]);
  EXPECT_DOUBLE_EQ(r.sigma[kParamEta], 0.0);  // held stays exact
  for (int c = 0; c < 3; ++c) {
    const double rel = 0.01 * (c + 1);
    EXPECT_NEAR(part[size_t(kParamKdR + c)], r.material.kd[c] * rel, 1e-15);
    EXPECT_NEAR(r.sigma[size_t(kParamKdR + c)], std::hypot(1e-3, r.material.kd[c] * rel), 1e-15);
  }
  const double scalar = std::sqrt(0.01 * 0.01 + 0.02 * 0.02 + 0.03 * 0.03) / 3.0;
  EXPECT_NEAR(part[kParamKs], r.material.ks[0] * scalar, 1e-15);
  EXPECT_NEAR(r.specular_reflectance_sigma[1], std::hypot(1e-4, 0.02 * scalar), 1e-15);
  EXPECT_DOUBLE_EQ(part[kParamAmbientG], 0.0);  // a held weight stays exact
  EXPECT_DOUBLE_EQ(r.sigma[kParamAmbientG], 0.0);
  EXPECT_DOUBLE_EQ(r.correlation(kParamAmbientG, kParamAmbientG), 0.0);
  // kd_r and ambient_r now share their light's error.
  EXPECT_NEAR(r.correlation(kParamKdR, kParamAmbientR),
              r.material.kd[0] * r.material.ambient[0] * 1e-4 /
                  (r.sigma[kParamKdR] * r.sigma[kParamAmbientR]),
              1e-12);
  EXPECT_LT(r.correlation(kParamM, kParamKdR), 0.5);  // diluted, not kept
  for (int i = 0; i < kNumMaterialParameters; ++i)
    for (int j = 0; j < kNumMaterialParameters; ++j)
      EXPECT_LE(std::abs(r.correlation(i, j)), 1.0 + 1e-12);
}

// Per-channel ks scales with its own channel's light.
TEST(Reference, ColouredSpecularScalesPerChannel) {
  FitResult r;
  r.material = AbsoluteTruth();
  r.material.colored_specular = true;
  r.material.ks = {0.06, 0.05, 0.04};
  r.covariance_ok = true;
  r.sigma.fill(0.0);
  r.correlation.setIdentity();
  for (int c = 0; c < 3; ++c) r.sigma[size_t(KsParameter(c))] = 1e-3;
  ReferenceMeasurement ref;
  ref.log_light_covariance = Eigen::Vector3d(0.01, 0.02, 0.03).cwiseAbs2().asDiagonal();
  const MaterialVector part = AddReferenceUncertainty(ref, &r);
  for (int c = 0; c < 3; ++c)
    EXPECT_NEAR(part[size_t(KsParameter(c))], r.material.ks[c] * 0.01 * (c + 1), 1e-15);
  EXPECT_NEAR(r.correlation(KsParameter(0), KsParameter(1)), 0.0, 1e-15);  // independent channels
}

// Seeded trials with noise: the absolute kd's 2-sigma bars cover the truth
// at their rate. The reference is small and dark, so its part dominates the
// sigma and the bars without it would not cover.
TEST(Reference, AbsoluteSigmasCoverTheTruthInSeededTrials) {
  Scene s;
  s.width = 200;
  s.height = 100;
  s.target = {50.2, 50.3, 40.0};
  s.reference = {150.4, 49.6, 12.0};
  s.noise = 0.01;
  s.supersamples = 1;
  const Material truth = AbsoluteTruth();
  const int trials = 30;
  int covered = 0, covered_without = 0, total = 0, ks_covered = 0, within_one = 0;
  double dominant = 0.0;
  for (int t = 0; t < trials; ++t) {
    s.seed = 100 + t;
    const FitJobResult r =
        FitCapture(Job(s, CircleArg(s.reference) + "=0.2"), TwoSpheres(truth, 0.2, s));
    ks_covered += std::abs(r.json["parameters"]["ks"].get<double>() - truth.ks[0]) <
                  2 * r.json["uncertainty"]["ks"].get<double>();
    for (int c = 0; c < 3; ++c) {
      const double error = r.json["parameters"]["kd"][c].get<double>() - truth.kd[c];
      const double sigma = r.json["uncertainty"]["kd"][c].get<double>();
      const double part = r.json["fit"]["uncertainty_parts"]["reference"]["kd"][c].get<double>();
      const double without = std::sqrt(std::max(sigma * sigma - part * part, 0.0));
      covered += std::abs(error) < 2 * sigma;
      within_one += std::abs(error) < sigma;
      covered_without += std::abs(error) < 2 * without;
      dominant += part / sigma;
      ++total;
    }
  }
  std::printf(
      "reference coverage: %d of %d kd channels within 2 sigma (%d without the "
      "reference part), %d within 1 sigma; mean reference share of sigma %.2f; ks %d of %d\n",
      covered,
      total,
      covered_without,
      within_one,
      dominant / total,
      ks_covered,
      trials);
  EXPECT_GE(covered, int(0.85 * total));
  // Nor much wider than they should be (68% within 1 sigma).
  EXPECT_GE(within_one, int(0.55 * total));
  EXPECT_LE(within_one, int(0.85 * total));
  EXPECT_GE(ks_covered, int(0.85 * trials));
  EXPECT_GT(dominant / total, 0.7);
  EXPECT_LT(covered_without, int(0.85 * total));
}

TEST(Reference, RefusesTheMeasuredSphereAsItsOwnReference) {
  Scene s;
  s.supersamples = 1;
  const Capture capture = TwoSpheres(AbsoluteTruth(), 0.5, s);
  EXPECT_THROW(FitCapture(Job(s, CircleArg(s.target) + "=0.5"), capture), UsageError);
  // The reference alone in the picture: no measured sphere besides it.
  Scene alone = s;
  alone.target = {-500, -500, 10};
  try {
    FitJobOptions job = Job(alone, "1=0.5");
    job.circle.clear();
    FitCapture(job, TwoSpheres(AbsoluteTruth(), 0.5, alone));
    ADD_FAILURE() << "fitted without a measured sphere";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("no sphere found besides the reference"),
              std::string::npos)
        << e.what();
  }
  // Nothing at all: the reference's own remedy is named.
  Scene none = alone;
  none.reference = {-900, -900, 10};
  try {
    FitCapture(Job(none, "1=0.5"), TwoSpheres(AbsoluteTruth(), 0.5, none));
    ADD_FAILURE() << "a reference found in an empty picture";
  } catch (const FitFailure& e) {
    EXPECT_NE(std::string(e.what()).find("--reference 1: "), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("--reference CX,CY,R=ALBEDO"), std::string::npos)
        << e.what();
  }
  // --sphere K and --reference K name one sphere: refused before any work.
  FitJobOptions same = Job(s, "2=0.5");
  same.circle.clear();
  same.sphere = 2;
  EXPECT_THROW(FitOptionsFromJob(same), UsageError);
  try {
    FitCapture(Job(s, "7=0.5"), capture);
    ADD_FAILURE() << "a seventh sphere accepted";
  } catch (const UsageError& e) {
    EXPECT_STREQ(e.what(), "--reference 7: only 2 spheres found");
  }
}

}  // namespace
}  // namespace ctfit
