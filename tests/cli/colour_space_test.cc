// The declared colour space through the real binary: an EXR in ACEScg
// (AP1 primaries, tagged by its chromaticities) is fitted in linear Rec.709
// and the JSON says what the file declared and what was done.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "../support/run_command.h"

namespace {
namespace fs = std::filesystem;
using ctfit::testing::RunCtfit;
using ctfit::testing::RunShell;

// Linear Rec.709 -> ACEScg (AP1) with Bradford adaptation, as the ACES
// reference prints it (the inverse of primaries_test.cc's published matrix),
// row by row for oiiotool's --ccmatrix:transpose=1 (column vectors).
constexpr const char* kRec709ToAp1 =
    "0.6131324224,0.3395380158,0.0474166960,0.0701243808,0.9163940113,0.0134515240,"
    "0.0205876575,0.1095745716,0.8697854040";
constexpr const char* kAp1Chromaticities = "0.713,0.293,0.165,0.830,0.128,0.044,0.32168,0.33767";

nlohmann::json Fit(const fs::path& image, const fs::path& json) {
  const auto r = RunCtfit("fit -q " + image.string() +
                          " --light 0.3,0.4,1 --circle 48,48,38.4 -o " + json.string());
  EXPECT_EQ(r.code, 0) << r.output;
  return nlohmann::json::parse(std::ifstream(json));
}

TEST(ColourSpace, AnAcesCgExrIsConvertedToRec709AndRecordedInTheJson) {
  if (RunShell("command -v oiiotool").code != 0)
    GTEST_SKIP() << "oiiotool is not installed: no way to write an EXR in ACEScg";
  const fs::path d = fs::temp_directory_path() / ("ctfit_colour_" + std::to_string(::getpid()));
  fs::create_directories(d);
  const fs::path plain = d / "plain.exr", aces = d / "aces.exr";
  ASSERT_EQ(RunCtfit("render -q -o " + plain.string() +
                     " --m 0.3 --eta 1.5 --ks 0.4 --kd 0.5,0.3,0.2 --size 96 --light 0.3,0.4,1")
                .code,
            0);
  const auto tag = RunShell("oiiotool " + plain.string() + " --ccmatrix:transpose=1 " +
                            kRec709ToAp1 + " --attrib:type=float[8] chromaticities " +
                            kAp1Chromaticities + " -o " + aces.string());
  ASSERT_EQ(tag.code, 0) << tag.output;

  const nlohmann::json untagged = Fit(plain, d / "plain.json");
  const nlohmann::json converted = Fit(aces, d / "aces.json");
  const double truth[3] = {0.5, 0.3, 0.2};
  for (int c = 0; c < 3; ++c) {
    // The untagged render's own error sets the tolerance.
    const double tolerance =
        std::max(2e-3, 2 * std::abs(untagged["parameters"]["kd"][c].get<double>() - truth[c]));
    EXPECT_NEAR(converted["parameters"]["kd"][c].get<double>(), truth[c], tolerance) << c;
  }
  const nlohmann::json& in = converted["inputs"][0];
  EXPECT_EQ(in["declared_colorspace"]["chromaticities"],
            nlohmann::json::parse(std::string("[") + kAp1Chromaticities + "]"));
  EXPECT_NE(in["primaries"].get<std::string>().find("converted from the file's chromaticities"),
            std::string::npos)
      << in;
  EXPECT_EQ(in["colorspace"], "linear");
  EXPECT_EQ(untagged["inputs"][0]["primaries"], "undeclared");
  EXPECT_TRUE(untagged["inputs"][0]["declared_colorspace"]["chromaticities"].is_null());
}

}  // namespace
