// End to end through the real binary: render -> fit -> compare with the truth.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "../support/run_command.h"

namespace {
namespace fs = std::filesystem;

using RunResult = ctfit::testing::CommandResult;
RunResult Ctfit(const std::string& args) { return ctfit::testing::RunCtfit(args); }

fs::path Dir() {
  const fs::path d = fs::temp_directory_path() / ("ctfit_cli_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

nlohmann::json Load(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

TEST(Cli, RenderThenFitRecoversTheTruthSidecar) {
  const fs::path d = Dir();
  const RunResult render = Ctfit("render -o " + (d / "s.exr").string() +
                                 " --m 0.25 --eta 1.7 --ks 0.45 --kd 0.5,0.35,0.2 --ambient 0.02 "
                                 "--light -0.5,0.2,1 --size 160x150 --circle 81.3,74.6,60.2");
  ASSERT_EQ(render.code, 0) << render.output;
  ASSERT_TRUE(fs::exists(d / "s.truth.json"));
  const RunResult fit = Ctfit("fit " + (d / "s.exr").string() +
                              " --light -0.5,0.2,1 --light-sigma 0 --circle 81.3,74.6,60.2 -o " +
                              (d / "fit.json").string());
  ASSERT_EQ(fit.code, 0) << fit.output;
  EXPECT_NE(fit.output.find("rmse "), std::string::npos) << fit.output;
  // eta is fitted: printed with its sigma, not as a prior.
  const size_t eta_at = fit.output.find("eta 1.");
  ASSERT_NE(eta_at, std::string::npos) << fit.output;
  EXPECT_EQ(fit.output.substr(fit.output.find(' ', eta_at + 4), 4), " ± ") << fit.output;
  const auto truth = Load(d / "s.truth.json")["parameters"];
  const auto got = Load(d / "fit.json");
  EXPECT_EQ(got["schema"], "ctfit.material/1");
  EXPECT_EQ(got["model"]["fresnel_angle"], "incidence");
  // A camera-like render (4 x 4 samples per pixel) and the fit's footprint
  // model agree to its tolerance (2e-5 of a pixel's value), which leaves the
  // weakly determined eta and ks within a few tenths of a percent.
  for (const char* k : {"m", "eta", "ks"}) {
    EXPECT_NEAR(
        got["parameters"][k].get<double>(), truth[k].get<double>(), 5e-3 * truth[k].get<double>())
        << k;
  }
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(got["parameters"]["kd"][c].get<double>(), truth["kd"][c].get<double>(), 1e-3);
  }
  EXPECT_TRUE(got["uncertainty"].is_object());
  EXPECT_EQ(got["inputs"][0]["sphere"]["radius"], 60.2);
  // An exact light and circle: every parameter measured.
  for (const char* k : {"m", "eta", "ks", "kd", "ambient"})
    EXPECT_EQ(got["fit"]["status"][k], "fitted") << k;
  EXPECT_EQ(got["fit"]["converged"], true);
}

TEST(Cli, RenderFromAFittedMaterialJson) {
  const fs::path d = Dir();
  ASSERT_EQ(
      Ctfit("render -o " + (d / "a.png").string() + " --m 0.3 --eta 1.5 --ks 0.3 --kd 0.4").code,
      0);
  const RunResult again =
      Ctfit("render -o " + (d / "b.exr").string() + " --material " + (d / "a.truth.json").string());
  EXPECT_EQ(again.code, 0) << again.output;
  EXPECT_EQ(Load(d / "b.truth.json")["parameters"], Load(d / "a.truth.json")["parameters"]);
}

TEST(Cli, BadOptionsExitTwoWithOneLineNamingTheOption) {
  const fs::path d = Dir();
  const RunResult r = Ctfit("render -o " + (d / "x.png").string() +
                            " --m 0.3 --eta 1.5 --ks 0.3 --kd 0.4 --light 1,2");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("ctfit render: error: --light"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(d / "x.png"));
  const RunResult z = Ctfit("render -o " + (d / "x.png").string() +
                            " --m 0.3 --eta 1.5 --ks 0.3 --kd 0.4 --light 0,0,0");
  EXPECT_EQ(z.code, 2) << z.output;
  const RunResult missing = Ctfit("render -o " + (d / "x.png").string() + " --m 0.3");
  EXPECT_EQ(missing.code, 2) << missing.output;
  EXPECT_FALSE(fs::exists(d / "x.png"));
}

TEST(Cli, UnreadableImageExitsThreeAndWritesNothing) {
  const fs::path d = Dir();
  std::ofstream(d / "fake.png") << "not an image";
  const RunResult r = Ctfit("fit " + (d / "fake.png").string() +
                            " --light 0,0,1 --circle 10,10,5 -o " + (d / "out.json").string());
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_NE(r.output.find("fake.png"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(d / "out.json"));
}

TEST(Cli, RefusesToOverwriteItsInput) {
  const fs::path d = Dir();
  ASSERT_EQ(
      Ctfit("render -o " + (d / "in.exr").string() + " --m 0.3 --eta 1.5 --ks 0.3 --kd 0.4").code,
      0);
  const auto before = fs::file_size(d / "in.exr");
  const RunResult r =
      Ctfit("fit " + (d / "in.exr").string() + " --light 0.3,0.4,1 --circle 128,128,102.4 -o " +
            (d / "in.exr").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_EQ(fs::file_size(d / "in.exr"), before);
}

TEST(Cli, SphereOutsideTheImageIsAFitFailure) {
  const fs::path d = Dir();
  ASSERT_EQ(
      Ctfit("render -o " + (d / "c.exr").string() + " --m 0.3 --eta 1.5 --ks 0.3 --kd 0.4").code,
      0);
  const RunResult r = Ctfit("fit " + (d / "c.exr").string() +
                            " --light 0,0,1 --circle 5000,5000,10 -o " + (d / "c.json").string());
  EXPECT_EQ(r.code, 4) << r.output;
  EXPECT_FALSE(fs::exists(d / "c.json"));
}

}  // namespace

namespace {

TEST(Cli, DetectPrintsTheSphereAndDrawsAnOverlay) {
  const fs::path d = Dir();
  ASSERT_EQ(Ctfit("render -o " + (d / "det.png").string() +
                  " --m 0.3 --eta 1.5 --ks 0.3 --kd 0.5,0.4,0.3 --size 300x240 --circle "
                  "140.3,118.6,80.4 --backdrop gradient")
                .code,
            0);
  const RunResult r =
      Ctfit("detect " + (d / "det.png").string() + " -o " + (d / "spheres.json").string() +
            " --overlay " + (d / "overlay.png").string());
  ASSERT_EQ(r.code, 0) << r.output;
  const auto list = Load(d / "spheres.json");
  ASSERT_EQ(list.size(), 1u);
  EXPECT_NEAR(list[0]["cx"].get<double>(), 140.3, 0.1);
  EXPECT_NEAR(list[0]["radius"].get<double>(), 80.4, 0.1);
  for (const char* key : {"score", "edge_points", "residual_px", "cy"})
    EXPECT_TRUE(list[0].contains(key)) << key;
  EXPECT_TRUE(fs::exists(d / "overlay.png"));
}

TEST(Cli, DetectWithoutASphereExitsFourWithAHint) {
  const fs::path d = Dir();
  ASSERT_EQ(Ctfit("render -o " + (d / "empty.png").string() +
                  " --m 0.3 --eta 1.5 --ks 0.3 --kd 0.5 --circle -500,-500,10 --backdrop gradient")
                .code,
            0);
  const RunResult r = Ctfit("detect " + (d / "empty.png").string());
  EXPECT_EQ(r.code, 4) << r.output;
  EXPECT_NE(r.output.find("--circle"), std::string::npos) << r.output;
  const RunResult f =
      Ctfit("fit " + (d / "empty.png").string() + " --light 0,0,1 -o " + (d / "e.json").string());
  EXPECT_EQ(f.code, 4) << f.output;
  EXPECT_FALSE(fs::exists(d / "e.json"));
}

TEST(Cli, FitRefusesADetectedSphereBelowTheConfidenceItIsGiven) {
  const fs::path d = Dir();
  const std::string image = (d / "conf.png").string();
  ASSERT_EQ(Ctfit("render -o " + image +
                  " --m 0.3 --eta 1.5 --ks 0.3 --kd 0.5 --size 120 --light 0.3,0.4,1")
                .code,
            0);
  // No detected sphere reaches confidence 1: exit 4 naming the confidence.
  const RunResult r = Ctfit("fit " + image + " --light 0.3,0.4,1 --min-confidence 1 -o " +
                            (d / "conf.json").string());
  EXPECT_EQ(r.code, 4) << r.output;
  EXPECT_NE(r.output.find("confidence"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(d / "conf.json"));
  // A given circle is used whatever its confidence.
  const RunResult c = Ctfit("fit " + image + " --light 0.3,0.4,1 --min-confidence 1 --circle " +
                            "60,60,48 -q -o " + (d / "conf.json").string());
  EXPECT_EQ(c.code, 0) << c.output;
}

TEST(Cli, FitFindsTheSphereItselfAndReadsALightsFile) {
  const fs::path d = Dir();
  const std::string material = " --m 0.2 --eta 1.6 --ks 0.5 --kd 0.5,0.3,0.2 --ambient 0.01";
  const char* lights[] = {"0.3,0.4,1", "-0.5,0.2,1", "0.1,-0.6,0.8"};
  std::ofstream list(d / "lights.txt");
  for (int k = 0; k < 3; ++k) {
    ASSERT_EQ(Ctfit("render -o " + (d / ("multi" + std::to_string(k) + ".exr")).string() +
                    material + " --size 220 --circle 108.2,112.7,85.3 --light " + lights[k])
                  .code,
              0);
    std::string l = lights[k];
    std::replace(l.begin(), l.end(), ',', ' ');
    list << l << "\n";
  }
  list.close();
  const RunResult r =
      Ctfit("fit " + (d / "multi0.exr").string() + " " + (d / "multi1.exr").string() + " " +
            (d / "multi2.exr").string() + " --lights " + (d / "lights.txt").string() +
            " --light-sigma 0 -o " + (d / "multi.json").string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("sphere detected in 3 of 3 images"), std::string::npos) << r.output;
  const auto j = Load(d / "multi.json");
  EXPECT_NEAR(j["inputs"][0]["sphere"]["radius"].get<double>(), 85.3, 0.1);
  EXPECT_EQ(j["inputs"].size(), 3u);
  // The detected circle is good to a few hundredths of a pixel, which is what
  // limits these parameters here.
  EXPECT_NEAR(j["parameters"]["m"].get<double>(), 0.2, 0.002);
  EXPECT_NEAR(j["parameters"]["eta"].get<double>(), 1.6, 0.05);
  EXPECT_NEAR(j["parameters"]["kd"][0].get<double>(), 0.5, 0.005);
  // And a report picture a person can judge the fit by.
  const RunResult rep = Ctfit(
      "fit " + (d / "multi0.exr").string() + " --light 0.3,0.4,1 --circle 108.2,112.7,85.3 -q -o " +
      (d / "single.json").string() + " --report " + (d / "report.png").string());
  ASSERT_EQ(rep.code, 0) << rep.output;
  EXPECT_GT(fs::file_size(d / "report.png"), 10000u);
  const RunResult bad = Ctfit(
      "fit " + (d / "multi0.exr").string() + " --light 0.3,0.4,1 --circle 108.2,112.7,85.3 -q -o " +
      (d / "never.json").string() + " --report " + (d / "report.bmpx").string());
  EXPECT_EQ(bad.code, 2) << bad.output;
  EXPECT_FALSE(fs::exists(d / "never.json"));
}

TEST(Cli, LightsFileWithTheWrongNumberOfRowsIsRefusedByName) {
  const fs::path d = Dir();
  ASSERT_EQ(
      Ctfit("render -o " + (d / "one.exr").string() + " --m 0.3 --eta 1.5 --ks 0.3 --kd 0.4").code,
      0);
  std::ofstream(d / "two_lights.txt") << "0 0 1\n0.1 0.2 0.9\n";
  const RunResult r = Ctfit("fit " + (d / "one.exr").string() + " --lights " +
                            (d / "two_lights.txt").string() + " --circle 128,128,102.4");
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_NE(r.output.find("two_lights.txt: 2 light directions for 1 images"), std::string::npos)
      << r.output;
  std::ofstream(d / "bad_lights.txt") << "0 0 x\n";
  const RunResult b = Ctfit("fit " + (d / "one.exr").string() + " --lights " +
                            (d / "bad_lights.txt").string() + " --circle 128,128,102.4");
  EXPECT_EQ(b.code, 3) << b.output;
  EXPECT_NE(b.output.find("bad_lights.txt:1"), std::string::npos) << b.output;
}

}  // namespace

namespace {

// The same inputs and options give the same JSON, apart from the timing.
TEST(Cli, FitIsDeterministicApartFromTiming) {
  const fs::path d = Dir();
  ASSERT_EQ(Ctfit("render -o " + (d / "det8.png").string() +
                  " --m 0.15 --eta 1.6 --ks 0.4 --kd 0.3,0.5,0.2 --noise 0.01 --seed 3 --size 200")
                .code,
            0);
  std::vector<nlohmann::json> runs;
  for (int k = 0; k < 3; ++k) {
    const fs::path out = d / ("det" + std::to_string(k) + ".json");
    ASSERT_EQ(
        Ctfit("fit " + (d / "det8.png").string() + " --light 0.3,0.4,1 -q -o " + out.string()).code,
        0);
    auto j = Load(out);
    j["fit"].erase("seconds");
    j["fit"].erase("timing");
    runs.push_back(j);
  }
  EXPECT_EQ(runs[0].dump(), runs[1].dump());
  EXPECT_EQ(runs[0].dump(), runs[2].dump());
}

}  // namespace

namespace {

// A capture where the sphere moved between shots and the lights are
// unknown: --detect-each finds each image's circle, --fit-light each light;
// the given directions are only compared. Plus --loss and --saturation.
TEST(Cli, FitLightWithASphereThatMovesBetweenImages) {
  const fs::path d = Dir();
  const std::string material =
      " --m 0.15 --eta 1.6 --ks 0.6 --kd 0.5,0.3,0.2 --ambient 0.01 --size 200";
  const char* lights[] = {"0.3,0.4,1", "-0.5,0.2,1", "0.1,-0.6,0.8"};
  const char* circles[] = {"100.3,98.2,70.4", "92.6,104.1,66.8", "106.9,101.5,74.2"};
  std::ofstream list(d / "moving_lights.txt");
  std::string images;
  for (int k = 0; k < 3; ++k) {
    const std::string image = (d / ("moving" + std::to_string(k) + ".exr")).string();
    ASSERT_EQ(
        Ctfit("render -o " + image + material + " --circle " + circles[k] + " --light " + lights[k])
            .code,
        0);
    images += " " + image;
    std::string l = lights[k];
    std::replace(l.begin(), l.end(), ',', ' ');
    list << l << "\n";
  }
  list.close();
  const fs::path out = d / "moving.json";
  const RunResult r = Ctfit("fit" + images + " --detect-each --fit-light --lights " +
                            (d / "moving_lights.txt").string() +
                            " --loss huber --loss-scale 0.05 -o " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("3 lights fitted"), std::string::npos) << r.output;
  const auto j = Load(out);
  EXPECT_EQ(j["fit"]["loss"]["kind"], "huber");
  EXPECT_EQ(j["fit"]["fit_light"], true);
  const double radii[] = {70.4, 66.8, 74.2};
  for (int k = 0; k < 3; ++k) {
    const auto& input = j["inputs"][k];
    EXPECT_NEAR(input["sphere"]["radius"].get<double>(), radii[k], 0.1) << k;
    EXPECT_EQ(input["light_source"], "fitted");
    EXPECT_EQ(input["light_fit"]["start_from"], "highlight");
    EXPECT_LT(input["light_fit"]["angle_to_given_deg"].get<double>(), 0.1) << k;
  }
  EXPECT_NEAR(j["parameters"]["m"].get<double>(), 0.15, 0.003);
  EXPECT_NEAR(j["parameters"]["kd"][0].get<double>(), 0.5, 0.005);

  // --saturation: pixels at or above the level leave the fit (as censored
  // observations), so the same image fits with fewer ordinary pixels.
  const std::string one =
      (d / "moving0.exr").string() + " --light 0.3,0.4,1 --circle 100.3,98.2,70.4 -q";
  const RunResult plain = Ctfit("fit " + one + " -o " + (d / "plain.json").string());
  const RunResult clipped =
      Ctfit("fit " + one + " --saturation 0.4 -o " + (d / "clipped.json").string());
  ASSERT_EQ(plain.code, 0) << plain.output;
  ASSERT_EQ(clipped.code, 0) << clipped.output;
  EXPECT_EQ(Load(d / "plain.json")["fit"]["saturated_pixels"], 0);
  EXPECT_GT(Load(d / "clipped.json")["fit"]["saturated_pixels"].get<int>(), 50);
  // Every pixel of the highlight's core is clipped: m rests on its shoulders
  // alone, along a valley that is flat in m (the fit warns of a rank-deficient
  // covariance), so where the solve stops moves with small changes to the
  // prediction: m 0.151 with a footprint tolerance of 1e-4, 0.139 with 2e-5.
  EXPECT_NEAR(Load(d / "clipped.json")["parameters"]["m"].get<double>(), 0.15, 0.015);
  EXPECT_EQ(Ctfit("fit " + one + " --saturation -1 -o " + (d / "never.json").string()).code, 2);
  EXPECT_EQ(Ctfit("fit " + one + " --loss tukey -o " + (d / "never.json").string()).code, 2);
  EXPECT_FALSE(fs::exists(d / "never.json"));
}

}  // namespace

namespace {

// A user mask keeps its zero area out of the fit (with --circle given, the
// mask need not be a disc).
TEST(Cli, MaskZeroAreaIsLeftOut) {
  const fs::path d = Dir();
  const std::string img = (d / "masked.png").string(), mask = (d / "half_mask.png").string();
  ASSERT_EQ(Ctfit("render -o " + img +
                  " --m 0.2 --eta 1.5 --ks 0.3 --kd 0.5 --size 128 --light 0.3,0.4,1")
                .code,
            0);
  ASSERT_EQ(ctfit::testing::RunShell("oiiotool --create 128x128 3 --fill:color=1,1,1 0,0,128,128 "
                                     "--fill:color=0,0,0 0,0,64,128 -d uint8 -o " +
                                     mask)
                .code,
            0);
  const std::string base = "fit " + img + " --light 0.3,0.4,1 --circle 64,64,51.2 -q -o ";
  ASSERT_EQ(Ctfit(base + (d / "all.json").string()).code, 0);
  ASSERT_EQ(Ctfit(base + (d / "half.json").string() + " --mask " + mask).code, 0);
  const int all = Load(d / "all.json")["fit"]["pixels"],
            half = Load(d / "half.json")["fit"]["pixels"];
  EXPECT_NEAR(double(half) / all, 0.5, 0.03);
  EXPECT_NEAR(Load(d / "half.json")["parameters"]["m"].get<double>(), 0.2, 0.005);
  EXPECT_EQ(
      Ctfit("fit " + img + " --light 0.3,0.4,1 --mask " + (d / "all.json").string() + " -q").code,
      3);
}

}  // namespace

namespace {

TEST(Cli, ColoredSpecularFitsAMetalsHighlightPerChannel) {
  const fs::path d = Dir();
  const std::string image = (d / "gold.exr").string();
  const RunResult render =
      Ctfit("render -o " + image +
            " --m 0.15 --eta 4 --ks 0.9,0.6,0.25 --kd 0.05,0.04,0.02 --ambient 0.01 "
            "--light 0.3,0.4,1 --size 160 --circle 80.3,79.8,64");
  ASSERT_EQ(render.code, 0) << render.output;
  EXPECT_TRUE(Load(d / "gold.truth.json")["parameters"]["ks"].is_array());
  const std::string out = (d / "gold.json").string();
  const RunResult fit = Ctfit("fit " + image +
                              " --light 0.3,0.4,1 --circle 80.3,79.8,64 --colored-specular "
                              "--fix eta=4 -q -o " +
                              out);
  ASSERT_EQ(fit.code, 0) << fit.output;
  EXPECT_NE(fit.output.find("ks (0.9"), std::string::npos) << fit.output;
  const auto j = Load(out);
  EXPECT_EQ(j["model"]["specular_color"], "per-channel");
  EXPECT_EQ(j["model"]["specular_colour"], "per-channel");  // the older spelling's alias
  const double want[] = {0.9, 0.6, 0.25};
  for (int c = 0; c < 3; ++c)
    EXPECT_NEAR(j["parameters"]["ks"][c].get<double>(), want[c], 0.01 * want[c]) << c;
  // The same image with one scalar ks fits visibly worse.
  const RunResult scalar =
      Ctfit("fit " + image + " --light 0.3,0.4,1 --circle 80.3,79.8,64 --fix eta=4 -q -o " +
            (d / "gold_scalar.json").string());
  ASSERT_EQ(scalar.code, 0) << scalar.output;
  EXPECT_GT(Load(d / "gold_scalar.json")["fit"]["rmse"].get<double>(),
            10 * j["fit"]["rmse"].get<double>());
  // The export carries the color: glTF's specularColorFactor is warm.
  const std::string gltf = (d / "gold.gltf").string();
  ASSERT_EQ(Ctfit("export " + out + " --to gltf -o " + gltf).code, 0);
  const auto color =
      Load(gltf)["materials"][0]["extensions"]["KHR_materials_specular"]["specularColorFactor"];
  EXPECT_GT(color[0].get<double>(), color[1].get<double>());
  EXPECT_GT(color[1].get<double>(), color[2].get<double>());
  // And render --material reads the per-channel ks back.
  const RunResult again =
      Ctfit("render -o " + (d / "gold_again.exr").string() + " --material " + out);
  ASSERT_EQ(again.code, 0) << again.output;
  EXPECT_TRUE(Load(d / "gold_again.truth.json")["parameters"]["ks"].is_array());
}

// The newcomer's case: one 8-bit 512^2 render, the sphere detected, one
// light. Before, eta 1.452 +- 0.00008 and ks 0.471 +- 0.00013 for truths 1.5
// and 0.4, with no warning: the detected circle's 0.02 px error moved ks 18%.
// Now the circle is estimated with the material and its uncertainty, with the
// light's, is in the sigmas: the truth lies within them, whatever the verdict.
TEST(Cli, OneLightOneDetectedSphereGivesHonestSigmas) {
  const fs::path d = Dir();
  const std::string image = (d / "newcomer.png").string();
  ASSERT_EQ(Ctfit("render -o " + image +
                  " --m 0.2 --eta 1.5 --ks 0.4 --kd 0.5,0.3,0.2 --light -0.5,0.2,1 --size 512")
                .code,
            0);
  const std::string out = (d / "newcomer.json").string();
  const RunResult fit = Ctfit("fit " + image + " --light -0.5,0.2,1 -o " + out);
  ASSERT_EQ(fit.code, 0) << fit.output;
  const auto j = Load(out);
  const double ks = j["parameters"]["ks"].get<double>(),
               sigma = j["uncertainty"]["ks"].get<double>();
  EXPECT_NEAR(ks, 0.4, 2 * sigma) << fit.output;
  if (j["fit"]["status"]["eta"] == "fitted") {
    EXPECT_NEAR(
        j["parameters"]["eta"].get<double>(), 1.5, 2 * j["uncertainty"]["eta"].get<double>())
        << fit.output;
  } else {
    EXPECT_EQ(j["fit"]["status"]["eta"], "prior") << fit.output;
    EXPECT_EQ(j["fit"]["status"]["ks"], "conditional") << fit.output;
  }
  // The circle: estimated back from the detection to the render's (256, 256, 204.8).
  EXPECT_TRUE(j["inputs"][0].contains("sphere_measured"));
  EXPECT_NEAR(j["inputs"][0]["sphere"]["cx"].get<double>(), 256.0, 0.01);
  EXPECT_NEAR(j["inputs"][0]["sphere"]["radius"].get<double>(), 204.8, 0.01);
  EXPECT_TRUE(j["determined"]["specular_reflectance"]["sigma"].is_number());
}

// Where the pictures cannot determine eta (one light, Fresnel at v.h: F is
// one number over the sphere), the summary says so in words, never with a
// sigma, and reports the measured ks F; --free-eta fits it anyway.
TEST(Cli, AnUndeterminedEtaIsHeldAtItsPriorAndSaidSo) {
  const fs::path d = Dir();
  const std::string image = (d / "half.exr").string();
  ASSERT_EQ(Ctfit("render -o " + image +
                  " --m 0.2 --eta 1.8 --ks 0.4 --kd 0.5,0.3,0.2 --light -0.5,0.2,1 --size 160 "
                  "--fresnel-angle half")
                .code,
            0);
  const std::string out = (d / "half.json").string();
  const RunResult fit = Ctfit(
      "fit " + image + " --light -0.5,0.2,1 --circle 80,80,64 --fresnel-angle half -o " + out);
  ASSERT_EQ(fit.code, 0) << fit.output;
  EXPECT_NE(fit.output.find("eta 1.5 (prior: not determined by these images)"), std::string::npos)
      << fit.output;
  EXPECT_NE(fit.output.find("measured: ks·F("), std::string::npos) << fit.output;
  const auto j = Load(out);
  EXPECT_EQ(j["fit"]["status"]["eta"], "prior");
  EXPECT_EQ(j["fit"]["status"]["ks"], "conditional");
  EXPECT_EQ(j["fit"]["eta_decision"]["determined"], false);
  EXPECT_EQ(j["fit"]["eta_decision"]["prior"], 1.5);
  const RunResult prior = Ctfit("fit " + image +
                                " --light -0.5,0.2,1 --circle 80,80,64 --fresnel-angle half "
                                "--eta-prior 1.7 -q -o " +
                                (d / "half17.json").string());
  ASSERT_EQ(prior.code, 0) << prior.output;
  EXPECT_EQ(Load(d / "half17.json")["parameters"]["eta"], 1.7);
  const RunResult free_fit = Ctfit("fit " + image +
                                   " --light -0.5,0.2,1 --circle 80,80,64 --fresnel-angle half "
                                   "--free-eta -q -o " +
                                   (d / "free.json").string());
  ASSERT_EQ(free_fit.code, 0) << free_fit.output;
  EXPECT_EQ(Load(d / "free.json")["fit"]["status"]["eta"], "fitted");
  EXPECT_NE(free_fit.output.find("eta is not determined"), std::string::npos) << free_fit.output;
  EXPECT_EQ(Ctfit("fit " + image + " --light -0.5,0.2,1 --free-eta --fix eta=1.5").code, 2);
}

TEST(Cli, NoSignalAndNoConvergenceExitFour) {
  const fs::path d = Dir();
  // A black picture with a circle given: nothing to fit.
  const std::string black = (d / "black.png").string();
  ASSERT_EQ(
      Ctfit("render -o " + black + " --m 0.2 --eta 1.5 --ks 0 --kd 0 --ambient 0 --size 64").code,
      0);
  const RunResult none =
      Ctfit("fit " + black + " --light 0,0,1 --circle 32,32,25 -o " + (d / "black.json").string());
  EXPECT_EQ(none.code, 4) << none.output;
  EXPECT_NE(none.output.find("no signal on the sphere: nothing to fit"), std::string::npos)
      << none.output;
  EXPECT_FALSE(fs::exists(d / "black.json"));
  // One iteration from a wrong start: exit 4, and the JSON says why.
  const std::string image = (d / "slow.exr").string();
  ASSERT_EQ(Ctfit("render -o " + image +
                  " --m 0.2 --eta 1.5 --ks 0.4 --kd 0.5,0.3,0.2 --light 0.3,0.4,1 --size 96")
                .code,
            0);
  const std::string out = (d / "slow.json").string();
  const RunResult slow = Ctfit(
      "fit " + image + " --light 0.3,0.4,1 --circle 48,48,38.4 --max-iterations 1 -q -o " + out);
  EXPECT_EQ(slow.code, 4) << slow.output;
  EXPECT_NE(slow.output.find("did not converge"), std::string::npos) << slow.output;
  ASSERT_TRUE(fs::exists(out));
  EXPECT_EQ(Load(out)["fit"]["converged"], false);
}

TEST(Cli, PerChannelKsFixNeedsColoredSpecular) {
  const fs::path d = Dir();
  const RunResult r = Ctfit("fit " + (d / "none.exr").string() + " --light 0,0,1 --fix ks_g=0.5");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("--colored-specular"), std::string::npos) << r.output;
  const RunResult rgb =
      Ctfit("fit " + (d / "none.exr").string() + " --light 0,0,1 --fix ks=0.5,0.4,0.3");
  EXPECT_EQ(rgb.code, 2) << rgb.output;
}

// A file decoded with the wrong transfer function gets a hint naming the
// option that swaps it: a 16-bit linear PNG read as sRGB, an 8-bit sRGB PNG
// read as linear; the right decodings get none.
TEST(Cli, AWrongToneCurveIsNamedWithTheOptionThatSwapsIt) {
  const fs::path d = Dir();
  const std::string material =
      " --m 0.3 --eta 1.5 --ks 0.3 --kd 0.5,0.3,0.2 --light 0.3,0.4,1 "
      "--size 200 --noise 0.003 -q -o ";
  const std::string linear16 = (d / "tone16.png").string(), srgb8 = (d / "tone8.png").string();
  ASSERT_EQ(Ctfit("render --bit-depth 16" + material + linear16).code, 0);
  ASSERT_EQ(Ctfit("render" + material + srgb8).code, 0);
  struct Case {
    std::string image, colorspace, hint;
  };
  const Case cases[] = {{linear16, "srgb", "--colorspace linear"},
                        {srgb8, "linear", "--colorspace srgb"},
                        {linear16, "auto", ""},
                        {srgb8, "auto", ""}};
  for (const Case& c : cases) {
    const RunResult r = Ctfit("fit " + c.image + " --light 0.3,0.4,1 --colorspace " + c.colorspace +
                              " --max-iterations 60 -o " + (d / "tone.json").string());
    SCOPED_TRACE(c.image + " --colorspace " + c.colorspace);
    if (c.hint.empty()) {
      EXPECT_EQ(r.code, 0) << r.output;
      EXPECT_EQ(r.output.find("tone curve"), std::string::npos) << r.output;
    } else {
      EXPECT_NE(r.output.find("the tone curve looks wrong"), std::string::npos) << r.output;
      EXPECT_NE(r.output.find(c.hint), std::string::npos) << r.output;
    }
  }
}

}  // namespace
