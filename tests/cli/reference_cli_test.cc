// `ctfit fit --reference` through the real binary: a picture with a grey ball
// of known albedo beside the measured sphere, under a coloured light.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "../support/run_command.h"
#include "../support/test_scenes.h"
#include "ctfit/image/image_io.h"
#include "ctfit/render/render_sphere.h"

namespace ctfit {
namespace {

TEST(CliReference, GreyBallBesideTheSphereMakesTheMaterialAbsolute) {
  const Eigen::Vector3d light_colour(1.8, 1.5, 1.1);
  RenderOptions o = testing::SideLitPairScene();
  // The measured material (absolute: kd (0.2, 0.12, 0.06), ks 0.05) as the
  // light shows it.
  const Image left = RenderSphere(
      testing::UnderLight(testing::MakeMaterial(0.25, 1.5, 0.05, {0.2, 0.12, 0.06}, {0, 0, 0}),
                          light_colour),
      o);
  o.circle = testing::kSideLitBallCircle;
  o.seed = 2;
  const Material grey =
      testing::MakeMaterial(0.3, 1.5, 0.0, light_colour * (0.18 / M_PI), Eigen::Vector3d::Zero());
  const Image right = RenderSphere(grey, o);
  const std::string image = testing::TempPath("reference_two.exr");
  const std::string out = testing::TempPath("reference_two.json");
  WriteImage(image, testing::SideBySide(left, right, 120), {});
  const auto r = testing::RunCtfit(
      "fit " + image +
      " --light 0.35,0.3,1 --circle 60.2,60.4,48 --reference 180.3,59.8,40=0.18 -o " + out);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("the measured weights come out absolute"), std::string::npos) << r.output;
  std::ifstream in(out);
  const nlohmann::json j = nlohmann::json::parse(in);
  const Eigen::Vector3d kd(0.2, 0.12, 0.06);
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(j["reference"]["light_intensity"][c].get<double>(), light_colour[c], 5e-3);
    EXPECT_NEAR(j["parameters"]["kd"][c].get<double>(), kd[c], 1e-3);
  }
  EXPECT_NEAR(j["parameters"]["ks"].get<double>(), 0.05, 1e-3);
  EXPECT_EQ(j["reference"]["albedo"][0].get<double>(), 0.18);

  // Both spheres detected: the grey ball (the more confident, number 1) and
  // the side-lit sphere, whose terminator lies a few pixels inside its
  // unlit rim on the black backdrop (a circle through both was 1.2 px off).
  const std::string detected = testing::TempPath("reference_two_detected.json");
  const auto d =
      testing::RunCtfit("fit " + image + " --light 0.35,0.3,1 --reference 1=0.18 -o " + detected);
  ASSERT_EQ(d.code, 0) << d.output;
  std::ifstream in_detected(detected);
  const nlohmann::json k = nlohmann::json::parse(in_detected);
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(k["reference"]["light_intensity"][c].get<double>(), light_colour[c], 5e-3);
    EXPECT_NEAR(k["parameters"]["kd"][c].get<double>(), kd[c], 1e-3);
    EXPECT_LE(std::abs(k["parameters"]["kd"][c].get<double>() - kd[c]),
              2 * k["uncertainty"]["kd"][c].get<double>());
    EXPECT_LE(k["parameters"]["ambient"][c].get<double>(),
              2 * k["uncertainty"]["ambient"][c].get<double>());
  }
}

}  // namespace
}  // namespace ctfit
