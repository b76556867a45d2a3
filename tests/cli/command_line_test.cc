// The command line as a newcomer meets it, through the real binary: options
// on either side of the images, errors that say what was meant, one
// vocabulary across commands, files with the ordinary mode.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "../support/run_command.h"
#include "ctfit/image/image_io.h"

namespace {
namespace fs = std::filesystem;

using RunResult = ctfit::testing::CommandResult;
RunResult Ctfit(const std::string& args) { return ctfit::testing::RunCtfit(args); }

fs::path Dir() {
  const fs::path d = fs::temp_directory_path() / ("ctfit_line_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

bool Has(const RunResult& r, const std::string& text) {
  return r.output.find(text) != std::string::npos;
}

// A small render of a plastic sphere at `path` (by default 96 px, centred
// circle of radius 38.4) under `light`.
void Render(const fs::path& path, const std::string& light, const std::string& size = "96") {
  const RunResult r =
      Ctfit("render -q -o " + path.string() +
            " --m 0.3 --eta 1.5 --ks 0.4 --kd 0.5,0.3,0.2 --size " + size + " --light " + light);
  ASSERT_EQ(r.code, 0) << r.output;
}

unsigned Mode(const fs::path& p) {
  struct stat s;
  EXPECT_EQ(stat(p.c_str(), &s), 0) << p;
  return s.st_mode & 07777;
}

TEST(CommandLine, OptionsGoBeforeOrAfterTheImagesAndRepeatOncePerValue) {
  const fs::path d = Dir();
  Render(d / "a.exr", "-0.5,0.2,1");
  Render(d / "b.exr", "0.4,0.3,1");
  const std::string circle = " --circle 48,48,38.4 ";
  // Options first: a multi-value option must not swallow the images.
  const RunResult before = Ctfit("fit -q --light -0.5,0.2,1 --light 0.4,0.3,1 --fix eta=1.5" +
                                 circle + (d / "a.exr").string() + " " + (d / "b.exr").string() +
                                 " -o " + (d / "before.json").string());
  ASSERT_EQ(before.code, 0) << before.output;
  const auto got = nlohmann::json::parse(std::ifstream(d / "before.json"));
  ASSERT_EQ(got["inputs"].size(), 2u);
  EXPECT_EQ(got["parameters"]["eta"], 1.5);
  // The same after the images.
  const RunResult after =
      Ctfit("fit -q " + (d / "a.exr").string() + circle + "--fix eta=1.5 --light -0.5,0.2,1 -o " +
            (d / "after.json").string());
  ASSERT_EQ(after.code, 0) << after.output;
  EXPECT_NEAR(
      nlohmann::json::parse(std::ifstream(d / "after.json"))["parameters"]["m"].get<double>(),
      0.3,
      0.01);
}

TEST(CommandLine, AVectorWithSpacesSaysToUseCommas) {
  const fs::path d = Dir();
  const RunResult r = Ctfit("render -o " + (d / "x.png").string() +
                            " --m 0.3 --eta 1.5 --ks 0.3 --kd 0.4 --light '0.5 0.2 1'");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(Has(r, "--light: '0.5 0.2 1': use commas: 0.5,0.2,1")) << r.output;
  const RunResult kd = Ctfit("render -o " + (d / "x.png").string() +
                             " --m 0.3 --eta 1.5 --ks 0.3 --kd '0.5 0.3 0.2'");
  EXPECT_EQ(kd.code, 2) << kd.output;
  EXPECT_TRUE(Has(kd, "use commas: 0.5,0.3,0.2")) << kd.output;
  EXPECT_FALSE(fs::exists(d / "x.png"));
}

TEST(CommandLine, UnknownWordsAreAnsweredWithWhatWasMeant) {
  const RunResult bare = Ctfit("");
  EXPECT_EQ(bare.code, 2);
  for (const char* command : {"render", "fit", "detect", "lights", "export", "preview"})
    EXPECT_TRUE(Has(bare, command)) << bare.output;
  const RunResult typo = Ctfit("fitt x.png");
  EXPECT_EQ(typo.code, 2);
  EXPECT_TRUE(Has(typo, "'fitt' is not a ctfit command; did you mean fit?")) << typo.output;
  const RunResult version = Ctfit("-V");
  EXPECT_EQ(version.code, 0) << version.output;
  EXPECT_EQ(Ctfit("--version").output, version.output);
  const RunResult v = Ctfit("-v");
  EXPECT_EQ(v.code, 2);
  EXPECT_TRUE(Has(v, "unknown option -v; did you mean -V?")) << v.output;
  const RunResult option = Ctfit("render --roughness 0.2 -o x.png");
  EXPECT_EQ(option.code, 2);
  EXPECT_TRUE(Has(option, "ctfit render: error: unknown option --roughness; did you mean --m?"))
      << option.output;
  EXPECT_FALSE(Has(option, "0.2 --roughness")) << option.output;
}

TEST(CommandLine, HelpForACommandShowsItsOptionsAndAnExample) {
  const RunResult help = Ctfit("help fit");
  EXPECT_EQ(help.code, 0) << help.output;
  EXPECT_TRUE(Has(help, "--light")) << help.output;
  EXPECT_TRUE(Has(help, "Example:")) << help.output;
  EXPECT_EQ(Ctfit("help fitt").code, 2);
}

// The script completes what the binary defines: commands, then options.
TEST(CommandLine, BashCompletionComesFromTheCommandsDefinitions) {
  const fs::path script = Dir() / "ctfit.bash";
  const RunResult made =
      ctfit::testing::RunShell(std::string(CTFIT_BINARY) + " completion bash > " + script.string());
  ASSERT_EQ(made.code, 0) << made.output;
  auto complete = [&](const std::string& words, int index) {
    return ctfit::testing::RunShell("bash -c 'source " + script.string() + "; COMP_WORDS=(" +
                                    words + "); COMP_CWORD=" + std::to_string(index) +
                                    "; _ctfit; echo \"${COMPREPLY[*]}\"'")
        .output;
  };
  EXPECT_EQ(complete("ctfit fi", 1), "fit\n");
  EXPECT_EQ(complete("ctfit fit --lig", 2), "--light --lights --light-sigma\n");
  EXPECT_EQ(complete("ctfit export --t", 2), "--to\n");
  EXPECT_EQ(complete("ctfit help pre", 2), "preview\n");
}

TEST(CommandLine, OutputsTakeTheUmaskModeAndAnOverwrittenFileKeepsItsOwn) {
  const fs::path d = Dir();
  const std::string args = " --m 0.3 --eta 1.5 --ks 0.3 --kd 0.4 --size 32 -o ";
  const RunResult r = ctfit::testing::RunShell("umask 022; " + std::string(CTFIT_BINARY) +
                                               " render" + args + (d / "m.png").string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(Mode(d / "m.png"), 0644u);
  EXPECT_EQ(Mode(d / "m.truth.json"), 0644u);
  fs::permissions(d / "m.png", fs::perms(0640));
  const RunResult again = ctfit::testing::RunShell("umask 022; " + std::string(CTFIT_BINARY) +
                                                   " render" + args + (d / "m.png").string());
  ASSERT_EQ(again.code, 0) << again.output;
  EXPECT_EQ(Mode(d / "m.png"), 0640u);
}

TEST(CommandLine, RenderWarnsOfAHiddenLightAndOfClippedPixels) {
  const fs::path d = Dir();
  const std::string material = " --m 0.3 --eta 1.5 --ks 0.3 --size 48 ";
  const RunResult behind =
      Ctfit("render -o " + (d / "behind.exr").string() + material + "--kd 0.4 --light 0,0,-1");
  EXPECT_EQ(behind.code, 0) << behind.output;
  EXPECT_TRUE(Has(behind, "warning: --light points straight away from the camera"))
      << behind.output;
  const RunResult bright =
      Ctfit("render -q -o " + (d / "bright.png").string() + material + "--kd 1.5 --light 0,0,1");
  EXPECT_EQ(bright.code, 0) << bright.output;
  EXPECT_TRUE(Has(bright, "pixels have a channel above 1, clipped")) << bright.output;
  // A float file keeps them: nothing to say.
  const RunResult exr =
      Ctfit("render -q -o " + (d / "bright.exr").string() + material + "--kd 1.5 --light 0,0,1");
  EXPECT_EQ(exr.code, 0) << exr.output;
  EXPECT_EQ(exr.output, "");
}

TEST(CommandLine, OneVocabularyAcrossCommands) {
  const fs::path d = Dir();
  Render(d / "p.exr", "0,0,1");
  const std::string truth = (d / "p.truth.json").string();
  // --size W or WxH for preview as for render, and -q everywhere.
  const RunResult preview =
      Ctfit("preview -q " + truth + " --size 64x40 -o " + (d / "pv.png").string());
  ASSERT_EQ(preview.code, 0) << preview.output;
  EXPECT_EQ(preview.output, "");
  const ctfit::Image shown = ctfit::ReadImage((d / "pv.png").string());
  EXPECT_EQ(shown.width, 64);
  EXPECT_EQ(shown.height, 40);
  // export: --to from -o's extension, and in any case.
  const RunResult inferred = Ctfit("export " + truth + " -o " + (d / "m.mtlx").string());
  ASSERT_EQ(inferred.code, 0) << inferred.output;
  EXPECT_TRUE(Has(inferred, "materialx")) << inferred.output;
  const RunResult upper = Ctfit("export -q " + truth + " --to GLTF -o " + (d / "m.json").string());
  ASSERT_EQ(upper.code, 0) << upper.output;
  EXPECT_NE(std::ifstream(d / "m.json").peek(), EOF);
  const RunResult unknown = Ctfit("export " + truth + " -o " + (d / "m.obj").string());
  EXPECT_EQ(unknown.code, 2);
  EXPECT_TRUE(Has(unknown, "--to: not given, and -o")) << unknown.output;
  EXPECT_FALSE(fs::exists(d / "m.obj"));
}

// A fit divides each picture by its light's intensity; preview --beside
// shows the render under that intensity again, so the halves match.
TEST(CommandLine, PreviewBesideAPhotoComparesLikeForLike) {
  const fs::path d = Dir();
  Render(d / "lit.exr", "0.3,0.4,1");
  // One intensity for all channels: a grey ks scales with it exactly.
  std::ofstream(d / "intensity.txt") << "2 2 2\n";
  const RunResult fit =
      Ctfit("fit -q " + (d / "lit.exr").string() +
            " --light 0.3,0.4,1 --circle 48,48,38.4 --fix eta=1.5 --intensities " +
            (d / "intensity.txt").string() + " -o " + (d / "lit.json").string());
  ASSERT_EQ(fit.code, 0) << fit.output;
  const RunResult preview = Ctfit("preview -q " + (d / "lit.json").string() + " --beside " +
                                  (d / "lit.exr").string() + " -o " + (d / "side.png").string());
  ASSERT_EQ(preview.code, 0) << preview.output;
  const ctfit::Image side = ctfit::ReadImage((d / "side.png").string());
  ASSERT_EQ(side.width, 2 * 96 + 4);
  for (const int x : {40, 48, 60}) {
    for (int c = 0; c < 3; ++c) {
      const float photo = side.rgb[size_t(3 * (48 * side.width + x) + c)];
      const float render = side.rgb[size_t(3 * (48 * side.width + x + 100) + c)];
      EXPECT_NEAR(render, photo, 0.02 * photo + 2e-3) << "x " << x << " channel " << c;
    }
  }
}

// On a terminal (script(1) gives the fit one) progress is one line updated
// in place, with the iteration limit; the summary then starts a line of its
// own. Progress begins after a second, so a machine that fits faster than
// that has nothing to show.
TEST(CommandLine, ProgressOnATerminalIsOneUpdatingLine) {
  if (ctfit::testing::RunShell("command -v script").code != 0)
    GTEST_SKIP() << "script(1) is not installed: no terminal to run the fit on";
  const fs::path d = Dir();
  Render(d / "slow.exr", "0.3,0.4,1", "200");
  const RunResult r = ctfit::testing::RunShell(
      "script -qec '" + std::string(CTFIT_BINARY) + " fit " + (d / "slow.exr").string() +
      " --light 0.3,0.4,1 --threads 1 --full-resolution -o /dev/null' /dev/null");
  ASSERT_EQ(r.code, 0) << r.output;
  if (!Has(r, "solve, pass 1: iteration"))
    GTEST_SKIP() << "the fit took under a second: no progress line to check";
  EXPECT_TRUE(Has(r, "\r\033[Kctfit fit: solve, pass 1: iteration")) << r.output;
  EXPECT_TRUE(Has(r, "; at most 200 iterations")) << r.output;
  EXPECT_TRUE(Has(r, "\nctfit fit: m 0.")) << r.output;
}

// A report shows every image: eight to a page, the rest on report.2.png.
TEST(CommandLine, ReportShowsEveryImageOnPages) {
  const fs::path d = Dir() / "pages";
  fs::create_directories(d);
  Render(d / "s1.exr", "0.3,0.4,1");
  std::string images = (d / "s1.exr").string();
  for (int k = 2; k <= 9; ++k) {
    fs::copy_file(d / "s1.exr", d / ("s" + std::to_string(k) + ".exr"));
    images += " " + (d / ("s" + std::to_string(k) + ".exr")).string();
  }
  const RunResult r = Ctfit("fit " + images + " --light 0.3,0.4,1 --circle 48,48,38.4 -o " +
                            (d / "fit.json").string() + " --report " + (d / "report.png").string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(Has(r, "report: " + (d / "report.2.png").string())) << r.output;
  const ctfit::Image first = ctfit::ReadImage((d / "report.png").string());
  const ctfit::Image second = ctfit::ReadImage((d / "report.2.png").string());
  EXPECT_GT(first.height, 4 * second.height);  // eight rows against one
  EXPECT_FALSE(fs::exists(d / "report.3.png"));
}

// Mirror balls under two lights, named as a glob finds them, and a mask.
TEST(CommandLine, LightsSkipsMasksAndNamesEachImageSoFitCatchesAWrongOrder) {
  const fs::path d = Dir() / "chrome";
  fs::create_directories(d);
  const std::string ball = " --m 0.02 --eta 1.5 --ks 1 --kd 0.02 --size 96 --backdrop flat ";
  for (const auto& [name, light] :
       {std::pair{"chrome.2.png", "0.3,0.2,1"}, std::pair{"chrome.10.png", "-0.2,0.4,1"}}) {
    ASSERT_EQ(Ctfit("render -q -o " + (d / name).string() + ball + "--light " + light).code, 0);
  }
  Render(d / "chrome.mask.png", "0,0,1");
  const std::string lights = (d / "lights.txt").string();
  // The shell's order: 10 before 2, and the mask among them.
  const std::string glob = (d / "chrome.10.png").string() + " " + (d / "chrome.2.png").string() +
                           " " + (d / "chrome.mask.png").string();
  const RunResult r = Ctfit("lights " + glob + " --circle 48,48,38.4 -o " + lights);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(Has(r, "skipping " + (d / "chrome.mask.png").string() + ": a mask")) << r.output;
  std::ifstream in(lights);
  std::string first, second;
  std::getline(in, first);
  std::getline(in, second);
  EXPECT_NE(first.find("# chrome.10.png"), std::string::npos) << first;
  EXPECT_NE(second.find("# chrome.2.png"), std::string::npos) << second;
  // fit reads the file (names as comments) and warns when the order differs.
  const RunResult fit =
      Ctfit("fit -q " + (d / "chrome.2.png").string() + " " + (d / "chrome.10.png").string() +
            " --lights " + lights + " --circle 48,48,38.4 --max-iterations 1 -o " +
            (d / "fit.json").string());
  EXPECT_TRUE(Has(fit,
                  "warning: " + lights +
                      ": light 1 is for chrome.10.png but image 1 is "
                      "chrome.2.png"))
      << fit.output;
}

}  // namespace
