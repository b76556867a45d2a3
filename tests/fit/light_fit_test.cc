// --fit-light: light directions fitted with the material, from the start
// the picture itself gives (detect/light_estimate.h).
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "../support/test_scenes.h"
#include "ctfit/detect/light_estimate.h"
#include "ctfit/fit/covariance.h"
#include "ctfit/fit/fit_material.h"
#include "ctfit/fit/parameterization.h"
#include "ctfit/fit/pixel_block_residual.h"

namespace ctfit {
namespace {

RenderOptions Scene(const Eigen::Vector3d& light, int size = 160) {
  return testing::CentreSampledScene(light, size);
}

const Eigen::Vector3d kLights[] = {{-0.3, 0.4, 1.0}, {0.6, 0.1, 1.0}, {0.1, -0.7, 0.8}};

TEST(LightEstimate, StartsFromTheHighlightOfAGlossySphere) {
  const Material glossy = testing::MakeMaterial(0.1, 1.6, 0.6, {0.5, 0.3, 0.2});
  for (const Eigen::Vector3d& light : kLights) {
    const Observation o = testing::RenderObservation(glossy, Scene(light));
    const LightEstimate start = EstimateLightDirection(*o.image, o.sphere);
    EXPECT_EQ(start.source, "highlight");
    EXPECT_LT(AngleBetweenDegrees(start.direction, light), 2.0) << light.transpose();
  }
}

TEST(LightEstimate, StartsFromTheShadingOfAMatteSphere) {
  const Material matte = testing::MakeMaterial(0.5, 1.5, 0.0, {0.6, 0.5, 0.4});
  for (const Eigen::Vector3d& light : kLights) {
    const Observation o = testing::RenderObservation(matte, Scene(light));
    const LightEstimate start = EstimateLightDirection(*o.image, o.sphere);
    EXPECT_EQ(start.source, "shading");
    EXPECT_LT(AngleBetweenDegrees(start.direction, light), 1.0) << light.transpose();
  }
}

// The detector's cue (about 4000 pixels of the disc, however large the
// sphere): the shading's light to within a degree, on a glossy sphere too
// (its highlight left out), and on a sphere far larger than the sample;
// nothing where the disc has no diffuse shading.
TEST(LightEstimate, ShadingAloneOnASampleOfTheDiscGivesTheLight) {
  const Material matte = testing::MakeMaterial(0.5, 1.5, 0.0, {0.6, 0.5, 0.4});
  const Material glossy = testing::MakeMaterial(0.1, 1.6, 0.6, {0.5, 0.3, 0.2});
  for (const Eigen::Vector3d& light : kLights) {
    for (const int size : {160, 800}) {
      for (const Material* m : {&matte, &glossy}) {
        const Observation o = testing::RenderObservation(*m, Scene(light, size));
        const auto l = ShadingLightDirection(*o.image, o.sphere);
        ASSERT_TRUE(l) << light.transpose() << " size " << size << " ks " << m->ks.x();
        EXPECT_LT(AngleBetweenDegrees(*l, light), 1.0)
            << light.transpose() << " size " << size << " ks " << m->ks.x();
      }
    }
  }
  // No diffuse shading (a black glossy ball): no light from it.
  const Material black = testing::MakeMaterial(0.05, 2.0, 0.8, {0, 0, 0}, {0, 0, 0});
  const Observation o = testing::RenderObservation(black, Scene(kLights[0]));
  EXPECT_FALSE(ShadingLightDirection(*o.image, o.sphere));
}

// Noiseless round trips: every light within 0.1 degree (the bar),
// the material within 1e-3, from the estimated starts.
TEST(LightFit, RecoversKnownLightDirectionsOnNoiselessRenders) {
  const Material materials[] = {testing::MakeMaterial(0.15, 1.6, 0.6, {0.5, 0.3, 0.2}),
                                testing::MakeMaterial(0.4, 2.0, 0.3, {0.2, 0.4, 0.6}),
                                testing::MakeMaterial(0.3, 1.5, 0.0, {0.6, 0.5, 0.4})};
  for (const Material& truth : materials) {
    SCOPED_TRACE("m " + std::to_string(truth.m) + " ks " + std::to_string(truth.ks.x()));
    std::vector<Observation> observations;
    for (const Eigen::Vector3d& light : kLights) {
      Observation o = testing::RenderObservation(truth, Scene(light));
      // The estimate, turned 3 degrees away: a shading start on a noiseless
      // Lambert sphere is already exact, and the fit must do the work.
      const Eigen::Vector3d estimate = EstimateLightDirection(*o.image, o.sphere).direction;
      const Eigen::Vector3d axis = estimate.cross(Eigen::Vector3d::UnitX()).normalized();
      o.light = Eigen::AngleAxisd(3.0 * M_PI / 180.0, axis) * estimate;
      EXPECT_GT(AngleBetweenDegrees(o.light, light), 0.5) << "the start is not already the answer";
      observations.push_back(o);
    }
    FitOptions options;
    options.selection.footprint_samples = 1;  // centre samples, like the render
    options.fit_light = true;
    if (truth.ks.x() == 0.0)
      options.fixed[kParamEta] = truth.eta;  // no specular: eta means nothing
    const FitResult r = FitMaterial(observations, options);
    ASSERT_TRUE(r.usable);
    ASSERT_EQ(r.lights.size(), 3u);
    for (size_t k = 0; k < 3; ++k) {
      EXPECT_LT(AngleBetweenDegrees(r.lights[k], kLights[k]), 0.1) << "light " << k;
      EXPECT_NEAR(r.lights[k].norm(), 1.0, 1e-12);
    }
    EXPECT_NEAR(r.material.ks.x(), truth.ks.x(), 1e-3 * truth.ks.x() + 1e-6);
    if (truth.ks.x() > 0) {  // without a lobe there is no m to measure
      EXPECT_NEAR(r.material.m, truth.m, 1e-3 * truth.m);
    }
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(r.material.kd[c], truth.kd[c], 1e-3 * truth.kd[c]);
    if (truth.ks.x() > 0) {
      EXPECT_NEAR(r.material.eta, truth.eta, 2e-3 * truth.eta);
    }
    ASSERT_EQ(r.light_sigma_deg.size(), 3u);
    for (double s : r.light_sigma_deg) EXPECT_GE(s, 0.0);
  }
}

// The marginal covariance with lights on their sphere manifold, against
// ceres::Covariance in the tangent space.
TEST(LightFit, CovarianceWithLightsMatchesCeres) {
  const Material truth = testing::MakeMaterial(0.2, 1.7, 0.4, {0.5, 0.3, 0.2});
  std::vector<PixelSamples> samples;
  std::vector<Eigen::Vector3d> lights;
  for (int k = 0; k < 2; ++k) {
    RenderOptions o = Scene(kLights[k], 64);
    o.noise_sigma = 0.01;
    o.seed = 3 + k;
    const Observation obs = testing::RenderObservation(truth, o);
    samples.push_back(SelectPixels(obs, k, {}));
    lights.push_back(kLights[k].normalized());
  }
  // Per-channel ks, so every slot of the block is a variable.
  const Parameterization param(samples[0].v_dot_h, true, true, /*colored_specular=*/true);
  MaterialVector x = param.FromMaterial(truth.ToVector());
  ceres::Problem problem;
  for (const PixelSamples& s : samples) {
    for (size_t b = 0; b < s.size(); b += 100) {
      problem.AddResidualBlock(
          PixelBlockResidual::Create(
              {&s, b, std::min(s.size(), b + 100), FresnelAngle::kIncidence, param, {}}, true),
          nullptr,
          x.data(),
          lights[s.observation].data());
    }
  }
  for (Eigen::Vector3d& l : lights) problem.SetManifold(l.data(), new ceres::SphereManifold<3>());
  const VariableCovariance ours =
      ComputeVariableCovariance(problem, x.data(), {}, 2, {lights[0].data(), lights[1].data()});
  ASSERT_TRUE(ours.ok);
  ASSERT_EQ(ours.light_covariance.size(), 2u);
  ceres::Covariance::Options options;
  options.algorithm_type = ceres::DENSE_SVD;
  ceres::Covariance reference(options);
  std::vector<std::pair<const double*, const double*>> blocks = {{x.data(), x.data()}};
  for (const Eigen::Vector3d& l : lights) blocks.push_back({l.data(), l.data()});
  ASSERT_TRUE(reference.Compute(blocks, &problem));
  // The material block's slots: the first NumVariables() of the vector.
  const int n = param.NumVariables();
  std::vector<double> c(size_t(n * n));
  reference.GetCovarianceBlockInTangentSpace(x.data(), x.data(), c.data());
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const double scale = std::sqrt(c[size_t(i * n + i)] * c[size_t(j * n + j)]);
      EXPECT_NEAR(ours.covariance(i, j), c[size_t(i * n + j)], 1e-7 * scale) << i << "," << j;
    }
  }
  for (size_t k = 0; k < lights.size(); ++k) {
    double l[4];
    reference.GetCovarianceBlockInTangentSpace(lights[k].data(), lights[k].data(), l);
    // The tangent bases of ours and Ceres' are the same manifold's, so the
    // matrices agree entry by entry.
    const Eigen::Map<const Eigen::Matrix<double, 2, 2, Eigen::RowMajor>> want(l);
    EXPECT_LT((ours.light_covariance[k] - want).norm(), 1e-7 * want.norm()) << "light " << k;
  }
}

}  // namespace
}  // namespace ctfit
