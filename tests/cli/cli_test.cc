// End to end through the real binary: render -> fit -> compare with the truth.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

namespace {
namespace fs = std::filesystem;

struct RunResult {
  int code;
  std::string output;  // stdout and stderr together
};

RunResult Ctfit(const std::string& args) {
  const std::string command = std::string(CTFIT_BINARY) + " " + args + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) out.append(buf.data(), n);
  const int status = pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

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
                        " --light -0.5,0.2,1 --circle 81.3,74.6,60.2 -o " + (d / "fit.json").string());
  ASSERT_EQ(fit.code, 0) << fit.output;
  EXPECT_NE(fit.output.find("rmse="), std::string::npos) << fit.output;
  const auto truth = Load(d / "s.truth.json")["parameters"];
  const auto got = Load(d / "fit.json");
  EXPECT_EQ(got["schema"], "ctfit.material/1");
  EXPECT_EQ(got["model"]["fresnel_angle"], "incidence");
  for (const char* k : {"m", "eta", "ks"}) {
    EXPECT_NEAR(got["parameters"][k].get<double>(), truth[k].get<double>(), 1e-4 * truth[k].get<double>()) << k;
  }
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(got["parameters"]["kd"][c].get<double>(), truth["kd"][c].get<double>(), 1e-4);
  }
  EXPECT_TRUE(got["uncertainty"].is_object());
  EXPECT_EQ(got["inputs"][0]["sphere"]["radius"], 60.2);
}

TEST(Cli, RenderFromAFittedMaterialJson) {
  const fs::path d = Dir();
  ASSERT_EQ(Ctfit("render -o " + (d / "a.png").string() + " --m 0.3 --eta 1.5 --ks 0.3 --kd 0.4").code, 0);
  const RunResult again = Ctfit("render -o " + (d / "b.exr").string() + " --material " + (d / "a.truth.json").string());
  EXPECT_EQ(again.code, 0) << again.output;
  EXPECT_EQ(Load(d / "b.truth.json")["parameters"], Load(d / "a.truth.json")["parameters"]);
}

TEST(Cli, BadOptionsExitTwoWithOneLineNamingTheOption) {
  const fs::path d = Dir();
  const RunResult r = Ctfit("render -o " + (d / "x.png").string() + " --m 0.3 --eta 1.5 --ks 0.3 --kd 0.4 --light 1,2");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("ctfit render: error: --light"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(d / "x.png"));
  const RunResult z = Ctfit("render -o " + (d / "x.png").string() + " --m 0.3 --eta 1.5 --ks 0.3 --kd 0.4 --light 0,0,0");
  EXPECT_EQ(z.code, 2) << z.output;
  const RunResult missing = Ctfit("render -o " + (d / "x.png").string() + " --m 0.3");
  EXPECT_EQ(missing.code, 2) << missing.output;
  EXPECT_FALSE(fs::exists(d / "x.png"));
}

TEST(Cli, UnreadableImageExitsThreeAndWritesNothing) {
  const fs::path d = Dir();
  std::ofstream(d / "fake.png") << "not an image";
  const RunResult r = Ctfit("fit " + (d / "fake.png").string() + " --light 0,0,1 --circle 10,10,5 -o " +
                      (d / "out.json").string());
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_NE(r.output.find("fake.png"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(d / "out.json"));
}

TEST(Cli, RefusesToOverwriteItsInput) {
  const fs::path d = Dir();
  ASSERT_EQ(Ctfit("render -o " + (d / "in.exr").string() + " --m 0.3 --eta 1.5 --ks 0.3 --kd 0.4").code, 0);
  const auto before = fs::file_size(d / "in.exr");
  const RunResult r = Ctfit("fit " + (d / "in.exr").string() + " --light 0.3,0.4,1 --circle 128,128,102.4 -o " +
                      (d / "in.exr").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_EQ(fs::file_size(d / "in.exr"), before);
}

TEST(Cli, SphereOutsideTheImageIsAFitFailure) {
  const fs::path d = Dir();
  ASSERT_EQ(Ctfit("render -o " + (d / "c.exr").string() + " --m 0.3 --eta 1.5 --ks 0.3 --kd 0.4").code, 0);
  const RunResult r = Ctfit("fit " + (d / "c.exr").string() + " --light 0,0,1 --circle 5000,5000,10 -o " +
                      (d / "c.json").string());
  EXPECT_EQ(r.code, 4) << r.output;
  EXPECT_FALSE(fs::exists(d / "c.json"));
}

}  // namespace
