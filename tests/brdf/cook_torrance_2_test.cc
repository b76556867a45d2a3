// cook-torrance-2 (brdf/cook_torrance_2_model.h): its linear form equals Cook
// and Torrance's mixture D = w1 D(m1) + w2 D(m2) with ks = ks1 + ks2, a
// hand-worked value, and its slots' names and domains.
#include <gtest/gtest.h>

#include <random>

#include "ctfit/brdf/cook_torrance_2_model.h"
#include "ctfit/material/material.h"

namespace ctfit {
namespace {

using Model = CookTorrance2Model;

TEST(CookTorrance2Model, ChannelEqualsThePapersMixture) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Vector3d n = Eigen::Vector3d(u(rng) - 0.5, u(rng) - 0.5, u(rng)).normalized();
    const Eigen::Vector3d l = Eigen::Vector3d(u(rng) - 0.5, u(rng) - 0.5, u(rng)).normalized();
    const ShadingCosines<double> c = ComputeShadingCosines<double>(n, l, {0, 0, 1});
    MaterialVector p{};
    p[kParamM] = 0.03 + 0.2 * u(rng);
    p[kParamM2] = 0.25 + 0.5 * u(rng);
    p[kParamEta] = 1.1 + 3 * u(rng);
    for (int i = kParamKs; i <= kParamAmbientB; ++i) p[i] = u(rng);
    p[kParamKsG] = p[kParamKsB] = p[kParamKs];
    p[kParamKs2] = u(rng);
    const FresnelAngle angle = trial % 2 ? FresnelAngle::kHalf : FresnelAngle::kIncidence;
    const double ks = p[kParamKs] + p[kParamKs2], w2 = p[kParamKs2] / ks;
    const double s = CookTorranceTwoSlopeS(c, p[kParamM], p[kParamM2], w2, p[kParamEta], angle);
    const auto basis = Model::Basis(c, p.data(), angle);
    for (int ch = 0; ch < 3; ++ch) {
      const double expected = CookTorranceChannel(
          DiffuseCosine(c), s, ks, p[kParamKdR + ch], p[kParamAmbientR + ch], 1.0);
      EXPECT_NEAR(ModelChannel<Model>(basis, p.data(), ch, false), expected, 1e-12 * expected);
    }
  }
}

// At n = l = v = h: D(m) = 1/m^2, G = 1, n.v = 1 and F = F0 = ((eta-1)/(eta+1))^2,
// so S = F0 (w1/m1^2 + w2/m2^2). m1 0.1, m2 0.4, w2 0.25, eta 1.5:
// 0.04 (0.75 x 100 + 0.25 x 6.25) = 3.0625.
TEST(CookTorrance2Model, HandWorkedValueAtNormalIncidence) {
  const Eigen::Vector3d z(0, 0, 1);
  const ShadingCosines<double> c = ComputeShadingCosines<double>(z, z, z);
  for (const FresnelAngle angle : {FresnelAngle::kIncidence, FresnelAngle::kHalf}) {
    EXPECT_NEAR(CookTorranceTwoSlopeS(c, 0.1, 0.4, 0.25, 1.5, angle), 3.0625, 1e-12);
  }
  MaterialVector p{};
  p[kParamM] = 0.1;
  p[kParamM2] = 0.4;
  p[kParamEta] = 1.5;
  p[kParamKs] = 0.75;   // ks w1 with ks = 1
  p[kParamKs2] = 0.25;  // ks w2
  p[kParamKdR] = 0.5;
  const auto basis = Model::Basis(c, p.data(), FresnelAngle::kIncidence);
  EXPECT_NEAR(ModelChannel<Model>(basis, p.data(), 0, false), 0.5 + 3.0625, 1e-12);
}

TEST(CookTorrance2Model, SlotsCarryTheJsonNamesAndDomains) {
  const ModelKind kind = ModelKind::kCookTorrance2;
  EXPECT_STREQ(Model::kName, "cook-torrance-2");
  EXPECT_EQ(ParseModelKind("cook-torrance-2"), kind);
  EXPECT_STREQ(MaterialParameterName(kParamM, false, kind), "m1");
  EXPECT_STREQ(MaterialParameterName(kParamKs, false, kind), "ks1");
  EXPECT_STREQ(MaterialParameterName(kParamM2, false, kind), "m2");
  EXPECT_EQ(MaterialParameterFromName("ks2", kind), int(kParamKs2));
  EXPECT_EQ(MaterialLowerBound(kParamM2, kind), kMinRoughness);
  EXPECT_TRUE(ModelUsesSlot(kind, kParamKs2));
  // The one-lobe models have no second lobe.
  EXPECT_FALSE(ModelUsesSlot(ModelKind::kCookTorrance, kParamM2));
  EXPECT_FALSE(ModelUsesSlot(ModelKind::kGltfPbr, kParamKs2));
  EXPECT_FALSE(MaterialParameterFromName("m2", ModelKind::kCookTorrance).has_value());
  EXPECT_FALSE(MaterialParameterFromName("", ModelKind::kCookTorrance).has_value());
  EXPECT_TRUE(IsNotAParameter(kParamM2, false, ModelKind::kCookTorrance));
  EXPECT_FALSE(IsNotAParameter(kParamM2, false, kind));
  EXPECT_TRUE(IsNotAParameter(kParamKsG, false, kind));  // the white highlight's copies
  std::vector<std::string> groups;
  for (const ParameterGroup& g : ParameterGroups(false, kind)) groups.push_back(g.name);
  EXPECT_EQ(groups, (std::vector<std::string>{"m1", "eta", "ks1", "kd", "ambient", "m2", "ks2"}));
  // A per-channel highlight is not this model's.
  Material m = Material::Plastic(0.1, 1.5, 0.3, {0.5, 0.3, 0.2});
  m.model = kind;
  m.m2 = 0.4;
  m.ks2 = 0.1;
  EXPECT_NO_THROW(m.Check());
  m.ks = {0.3, 0.2, 0.1};
  m.colored_specular = true;
  EXPECT_THROW(m.Check(), std::invalid_argument);
}

// The renderer's ShadeMaterial: the light's intensity scales both lobes,
// not the diffuse term (I = ambient + kd n.l + ks Is S).
TEST(CookTorrance2Model, LightIntensityScalesBothLobes) {
  Material m = Material::Plastic(0.1, 1.5, 0.3, {0.5, 0.3, 0.2});
  m.model = ModelKind::kCookTorrance2;
  m.m2 = 0.4;
  m.ks2 = 0.2;
  const Eigen::Vector3d n = Eigen::Vector3d(0.1, 0.05, 1).normalized(), l(0.2, 0.1, 1);
  const Eigen::Vector3d one = ShadeMaterial(m, n, l.normalized(), Eigen::Vector3d::Ones());
  const Eigen::Vector3d two = ShadeMaterial(m, n, l.normalized(), Eigen::Vector3d::Constant(2));
  const double diffuse = std::max(0.0, n.dot(l.normalized()));
  for (int c = 0; c < 3; ++c) {
    const double specular = one[c] - m.kd[c] * diffuse;
    EXPECT_GT(specular, 0.0);
    EXPECT_NEAR(two[c], m.kd[c] * diffuse + 2 * specular, 1e-12);
  }
  // MaterialTerms' specular part is both lobes, weights included.
  const ShadingTerms terms =
      MaterialTerms(m, ComputeShadingCosines<double>(n, l.normalized(), {0, 0, 1}));
  EXPECT_NEAR(terms.specular.x(), one.x() - m.kd.x() * diffuse, 1e-12);
}

}  // namespace
}  // namespace ctfit
