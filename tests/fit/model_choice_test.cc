// `fit --model auto`: on pictures rendered with one model, the choice is that
// model, by held-out images where there are four or more, by BIC otherwise.
#include "ctfit/fit/model_choice.h"

#include <gtest/gtest.h>

#include "../support/test_scenes.h"

namespace ctfit {
namespace {

Material GltfMaterial() {
  Material m = Material::Plastic(0.35, 1.5, 2.0, Eigen::Vector3d(0.6, 0.4, 0.3) * 2.0 / M_PI);
  m.model = ModelKind::kGltfPbr;
  m.fresnel_angle = FresnelAngle::kHalf;
  return m;
}

std::vector<Observation> Capture(const Material& truth, size_t count) {
  const Eigen::Vector3d lights[] = {
      {0.3, 0.4, 1.0}, {-0.5, 0.2, 1.0}, {0.1, -0.6, 1.0}, {0.7, 0.1, 0.8}};
  std::vector<Observation> out;
  for (size_t k = 0; k < count; ++k)
    out.push_back(testing::RenderObservation(truth, testing::CentreSampledScene(lights[k], 96)));
  return out;
}

FitOptions Options() {
  FitOptions options;
  options.selection.footprint_samples = 1;
  options.light_sigma_deg = 0.0;
  return options;
}

const ModelScore& ScoreOf(const ModelChoice& c, ModelKind model) {
  for (const ModelScore& s : c.scores)
    if (s.model == model) return s;
  throw std::logic_error("no score");
}

TEST(ModelChoice, HeldOutImagesPickTheModelThatMadeThem) {
  Material two_lobes = testing::MakeMaterial(0.08, 1.5, 0.3, {0.5, 0.3, 0.2});
  two_lobes.model = ModelKind::kCookTorrance2;
  two_lobes.m2 = 0.35;
  two_lobes.ks2 = 0.15;
  // Each truth, and a model that cannot make its pictures.
  const std::pair<Material, ModelKind> cases[] = {
      {GltfMaterial(), ModelKind::kCookTorrance},
      {testing::MakeMaterial(0.12, 1.6, 0.4, {0.5, 0.3, 0.2}), ModelKind::kGltfPbr},
      {two_lobes, ModelKind::kCookTorrance}};
  for (const auto& [truth, wrong_model] : cases) {
    const ModelChoice c = ChooseModel(Capture(truth, 4), Options());
    SCOPED_TRACE(c.reason);
    EXPECT_TRUE(c.cross_validated);
    // One lobe is chosen over two that predict it alike (the second lobe
    // adds nothing a held-out image can see).
    EXPECT_EQ(c.chosen, truth.model);
    const ModelScore& right = ScoreOf(c, truth.model);
    const ModelScore& wrong = ScoreOf(c, wrong_model);
    ASSERT_TRUE(right.usable && wrong.usable);
    // Its own model predicts the unseen lights to the render's precision; the
    // other cannot.
    EXPECT_LT(right.held_out_relative_rmse, 1e-3);
    EXPECT_GT(wrong.held_out_relative_rmse, 3 * right.held_out_relative_rmse);
    EXPECT_NE(c.reason.find("held-out"), std::string::npos);
    // Where a model with more parameters scored lower, the reason says why
    // it was not taken.
    for (const ModelScore& s : c.scores)
      if (s.usable && s.held_out_relative_rmse < right.held_out_relative_rmse)
        EXPECT_NE(c.reason.find(std::string(ModelKindName(s.model)) + " predicts better by less"),
                  std::string::npos);
  }
}

TEST(ModelChoice, OneImageIsDecidedByBic) {
  const ModelChoice c = ChooseModel(Capture(GltfMaterial(), 1), Options());
  EXPECT_FALSE(c.cross_validated);
  EXPECT_EQ(c.chosen, ModelKind::kGltfPbr) << c.reason;
  EXPECT_NE(c.reason.find("BIC"), std::string::npos);
  EXPECT_EQ(ModelChoiceTable(c).size(), 4u);  // a header and each model
}

}  // namespace
}  // namespace ctfit
