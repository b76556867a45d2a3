// Hostile input through the real binary: each case must end with its exit
// code, one error line naming the file or option, and no output file.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "../support/run_command.h"

namespace {
namespace fs = std::filesystem;

using Outcome = ctfit::testing::CommandResult;
Outcome Ctfit(const std::string& args) { return ctfit::testing::RunCtfit(args); }

fs::path Dir() {
  const fs::path d = fs::temp_directory_path() / ("ctfit_bad_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

// A case's command line with every "{d}" replaced by the test's folder.
std::string InDir(std::string args, const fs::path& dir) {
  for (size_t at; (at = args.find("{d}")) != std::string::npos;) args.replace(at, 3, dir.string());
  return args;
}

void Truncate(const fs::path& from, const fs::path& to, size_t bytes) {
  std::ifstream in(from, std::ios::binary);
  std::string data(bytes, '\0');
  in.read(data.data(), std::streamsize(bytes));
  std::ofstream(to, std::ios::binary).write(data.data(), in.gcount());
}

class BadInput : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    d_ = Dir();
    for (const char* name : {"ok.png", "ok.exr", "ok.jpg"}) {
      ASSERT_EQ(Ctfit("render -o " + (d_ / name).string() +
                      " --m 0.3 --eta 1.5 --ks 0.3 --kd 0.5 --size 96")
                    .code,
                0);
    }
    Truncate(d_ / "ok.png", d_ / "trunc.png", 300);
    Truncate(d_ / "ok.jpg", d_ / "trunc.jpg", 600);
    Truncate(d_ / "ok.exr", d_ / "trunc.exr", 2000);
    std::ofstream(d_ / "empty.png");
    std::ofstream(d_ / "text.png") << "not a picture\n";
    fs::create_directories(d_ / "folder.png");
    std::ofstream(d_ / "bad.json") << "{\"parameters\": {\"m\": 0.3, \"eta\": \"glass\"}}";
    std::ofstream(d_ / "broken.json") << "{\"parameters\": ";
    std::ofstream(d_ / "negative.json")
        << "{\"parameters\": {\"m\": 0.3, \"eta\": 1.5, \"ks\": -1, \"kd\": 0.5}}";
    std::ofstream(d_ / "two.txt") << "0 0 1\n0 0.1 1\n";
    std::ofstream(d_ / "word.txt") << "0 zero 1\n";
  }
  static fs::path d_;
};
fs::path BadInput::d_;

struct Case {
  std::string args;  // with {d} for the folder
  int code;
  std::string mentions;  // the error line must contain this
};

TEST_F(BadInput, EachFailsCleanlyWithItsExitCodeAndNoOutput) {
  const std::string out = " -o {d}/out.json";
  const Case cases[] = {
      {"fit {d}/missing.png --light 0,0,1" + out, 3, "missing.png: no such file"},
      {"fit {d}/folder.png --light 0,0,1" + out, 3, "folder.png: is a directory"},
      {"fit {d}/empty.png --light 0,0,1" + out, 3, "empty.png"},
      {"fit {d}/text.png --light 0,0,1" + out, 3, "text.png"},
      {"fit {d}/trunc.png --light 0,0,1" + out, 3, "trunc.png"},
      {"fit {d}/trunc.jpg --light 0,0,1" + out, 3, "trunc.jpg"},
      {"fit {d}/trunc.exr --light 0,0,1" + out, 3, "trunc.exr"},
      {"fit {d}/ok.png --light 0,0,0" + out, 2, "--light"},
      {"fit {d}/ok.png --light nan,0,1" + out, 2, "--light"},
      {"fit {d}/ok.png --light 0,0,-1" + out, 2, "--light"},
      {"fit {d}/ok.png --light 1,2" + out, 2, "--light"},
      {"fit {d}/ok.png --light 0,0,1 --circle 48,48,-3" + out, 2, "--circle"},
      {"fit {d}/ok.png --light 0,0,1 --circle 48,48" + out, 2, "--circle"},
      {"fit {d}/ok.png --light 0,0,1 --fix m=abc" + out, 2, "--fix m"},
      {"fit {d}/ok.png --light 0,0,1 --fix eta=0.5" + out, 2, "--fix eta"},
      {"fit {d}/ok.png --light 0,0,1 --fix shine=1" + out, 2, "shine"},
      {"fit {d}/ok.png --light 0,0,1 --max-iterations -4" + out, 2, "max-iterations"},
      {"fit {d}/ok.png --light 0,0,1 --reference 2" + out, 2, "--reference: '2': give K=ALBEDO"},
      {"fit {d}/ok.png --light 0,0,1 --reference 2=1.5" + out, 2, "the albedo is a reflectance"},
      {"fit {d}/ok.png --light 0,0,1 --reference 3=0.5" + out,
       2,
       "--reference 3: only 1 sphere found"},
      {"fit {d}/ok.png --lights {d}/two.txt" + out, 3, "two.txt: 2 light directions for 1 images"},
      {"fit {d}/ok.png --lights {d}/word.txt" + out, 3, "word.txt:1"},
      {"fit {d}/ok.png --light 0,0,1 --circle 5000,5000,10" + out, 4, "ok.png"},
      {"fit {d}/ok.png --light 0,0,1 -o {d}/ok.png", 2, "refusing to overwrite"},
      {"fit {d}/ok.png --light 0,0,1 -o {d}/nowhere/out.json", 3, "does not exist"},
      {"render --material {d}/bad.json -o {d}/out.png",
       3,
       "bad.json: parameters.eta is not a number"},
      {"render --material {d}/broken.json -o {d}/out.png", 3, "broken.json: not valid JSON"},
      {"render --material {d}/negative.json -o {d}/out.png", 3, "negative.json: ks"},
      {"render --m 0.3 --eta 1.5 --ks 0.3 --kd 0.5 --size 0 -o {d}/out.png", 2, "--size"},
      {"render --m 0.3 --eta 1.5 --ks 0.3 --kd 0.5 --size 100000x100000 -o {d}/out.png", 2, "size"},
      {"render --m 0.3 --eta 1.5 --ks 0.3 --kd 0.5 -o {d}/out.bmpx", 2, "out.bmpx"},
      {"render --m -1 --eta 1.5 --ks 0.3 --kd 0.5 -o {d}/out.png", 2, "m = -1"},
      {"detect {d}/text.png -o {d}/out.json", 3, "text.png"},
      {"bogus", 2, "not a ctfit command"},
  };
  for (const Case& c : cases) {
    const std::string args = InDir(c.args, d_);
    fs::remove(d_ / "out.json");
    fs::remove(d_ / "out.png");
    const Outcome r = Ctfit(args);
    EXPECT_EQ(r.code, c.code) << args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.mentions), std::string::npos) << args << "\n" << r.output;
    EXPECT_NE(r.output.find("error"), std::string::npos) << args << "\n" << r.output;
    EXPECT_FALSE(fs::exists(d_ / "out.json")) << args;
    EXPECT_FALSE(fs::exists(d_ / "out.png")) << args;
    EXPECT_TRUE(fs::exists(d_ / "ok.png"));
  }
  // No temporary files left behind by any of them.
  for (const auto& e : fs::directory_iterator(d_)) {
    EXPECT_NE(e.path().filename().string().rfind(".out.", 0), 0u) << e.path();
  }
}

}  // namespace

namespace {

// A PNG whose header claims width x height, with no pixel data.
void WritePngHeader(const fs::path& path, uint32_t width, uint32_t height) {
  auto be32 = [](uint32_t v) {
    return std::string{char(v >> 24), char((v >> 16) & 255), char((v >> 8) & 255), char(v & 255)};
  };
  // CRC-32 of a chunk's type and data (PNG's polynomial).
  auto crc32 = [](const std::string& chunk) {
    uint32_t crc = 0xffffffffu;
    for (unsigned char c : chunk) {
      crc ^= c;
      for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xedb88320u & (0u - (crc & 1u)));
    }
    return crc ^ 0xffffffffu;
  };
  const std::string ihdr = "IHDR" + be32(width) + be32(height) + std::string{8, 2, 0, 0, 0};
  // An (empty) IDAT so that a decoder reads the header and stops there.
  std::ofstream(path, std::ios::binary)
      << std::string("\x89PNG\r\n\x1a\n", 8) << be32(13) << ihdr << be32(crc32(ihdr)) << be32(0)
      << "IDAT" << be32(crc32("IDAT")) << be32(0) << "IEND" << be32(crc32("IEND"));
}

Outcome Shell(const std::string& command) { return ctfit::testing::RunShell(command); }

// Unusual but valid pixel layouts fit; pictures with nothing to fit fail with
// exit 4 and a hint; a giant header is refused before allocation.
TEST(BadInputMore, OddFilesFitOrFailCleanly) {
  const fs::path d = Dir() / "odd";
  fs::create_directories(d);
  const std::string sphere = " --m 0.3 --eta 1.5 --ks 0.3 --kd 0.5 --size 96 --light 0,0,1";
  ASSERT_EQ(Ctfit("render -o " + (d / "rgb.exr").string() + sphere).code, 0);
  ASSERT_EQ(Ctfit("render -o " + (d / "rgb16.png").string() + sphere + " --bit-depth 16").code, 0);
  const std::string oiio = "oiiotool " + (d / "rgb.exr").string();
  ASSERT_EQ(Shell(oiio + " --ch R -d uint8 -o " + (d / "grey.png").string()).code, 0);
  ASSERT_EQ(Shell(oiio + " --ch R,G=1 -d uint8 -o " + (d / "grey_alpha.png").string()).code, 0);
  ASSERT_EQ(Shell(oiio + " --ch R,G,B,A=1 -d uint8 -o " + (d / "rgba.png").string()).code, 0);
  ASSERT_EQ(Shell(oiio + " -d half -o " + (d / "half.exr").string()).code, 0);
  // NaN and Inf on part of the sphere: those pixels are skipped.
  ASSERT_EQ(
      Shell("/usr/bin/python3 -c \"import OpenImageIO as oiio, numpy as np; b=oiio.ImageBuf('" +
            (d / "rgb.exr").string() +
            "'); a=b.get_pixels(oiio.FLOAT); a[40:44,40:60,:]=np.nan; "
            "a[50:52,30:60,1]=np.inf; o=oiio.ImageBuf(oiio.ImageSpec(96,96,3,oiio.FLOAT)); "
            "o.set_pixels(o.roi, a); "
            "o.write('" +
            (d / "nan.exr").string() + "'); a[:]=np.nan; o.set_pixels(o.roi, a); o.write('" +
            (d / "all_nan.exr").string() + "')\"")
          .code,
      0);
  ASSERT_EQ(
      Shell(oiio + " --fill:color=0,0,0 0,0,96,96 -d uint8 -o " + (d / "black.png").string()).code,
      0);
  ASSERT_EQ(
      Shell(oiio + " --fill:color=1,1,1 0,0,96,96 -d uint8 -o " + (d / "white.png").string()).code,
      0);
  ASSERT_EQ(Shell("oiiotool --create 1x1 3 -d uint8 -o " + (d / "one.png").string()).code, 0);
  ASSERT_EQ(Ctfit("render -o " + (d / "cut.png").string() + sphere + " --circle 10,48,38").code, 0);
  WritePngHeader(d / "giant.png", 100000, 100000);

  const fs::path out = d / "out.json";
  for (const std::string name :
       {"grey.png", "grey_alpha.png", "rgba.png", "rgb16.png", "half.exr", "nan.exr"}) {
    fs::remove(out);
    const Outcome r = Ctfit("fit " + (d / name).string() +
                            " --light 0,0,1 --circle 48,48,38.4 -q -o " + out.string());
    EXPECT_EQ(r.code, 0) << name << "\n" << r.output;
    EXPECT_TRUE(fs::exists(out)) << name;
  }
  // A sphere cut by the border: fitted from the part in view.
  fs::remove(out);
  const Outcome cut = Ctfit("fit " + (d / "cut.png").string() +
                            " --light 0,0,1 --circle 10,48,38 -q -o " + out.string());
  EXPECT_EQ(cut.code, 0) << cut.output;
  const Case failures[] = {
      {"fit {d}/all_nan.exr --light 0,0,1 --circle 48,48,38.4", 4, "all_nan.exr"},
      {"fit {d}/black.png --light 0,0,1", 4, "no sphere found"},
      {"fit {d}/white.png --light 0,0,1", 4, "no sphere found"},
      {"fit {d}/one.png --light 0,0,1", 4, "one.png"},
      {"fit {d}/giant.png --light 0,0,1", 3, "refusing to allocate"},
      {"detect {d}/giant.png", 3, "refusing to allocate"},
      {"fit {d}/rgb.exr --light 0,0,1 --max-pixels 1000", 3, "more than the limit of 1000"},
      {"fit {d}/rgb.exr --light 0,0,1 --max-pixels 0", 2, "max-pixels"},
      {"fit {d}/rgb.exr --light 0,0,1 --circle 48,48,38.4 -o /proc/ctfit_out.json",
       3,
       "ctfit_out.json"},
  };
  for (const Case& c : failures) {
    const std::string args = InDir(c.args, d);
    fs::remove(out);
    const Outcome r =
        Ctfit(args + (args.find(" -o ") == std::string::npos ? " -o " + out.string() : ""));
    EXPECT_EQ(r.code, c.code) << args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.mentions), std::string::npos) << args << "\n" << r.output;
    EXPECT_FALSE(fs::exists(out)) << args;
  }
}

// Two processes writing the same output at once: the file that remains is
// one of them whole, never a mix, and no temporary file is left.
TEST(BadInputMore, ConcurrentWritersLeaveOneWholeFile) {
  const fs::path d = Dir() / "concurrent";
  fs::create_directories(d);
  const std::string a = (d / "a.exr").string(), b = (d / "b.exr").string(),
                    out = (d / "same.json").string();
  ASSERT_EQ(
      Ctfit("render -o " + a + " --m 0.2 --eta 1.5 --ks 0.3 --kd 0.5 --size 96 --light 0,0,1").code,
      0);
  ASSERT_EQ(
      Ctfit("render -o " + b + " --m 0.4 --eta 1.5 --ks 0.3 --kd 0.2 --size 96 --light 0,0,1").code,
      0);
  for (int round = 0; round < 3; ++round) {
    const std::string fit = std::string(CTFIT_BINARY) + " fit ";
    const Outcome r =
        Shell("(" + fit + a + " --light 0,0,1 --circle 48,48,38.4 -q -o " + out + " & " + fit + b +
              " --light 0,0,1 --circle 48,48,38.4 -q -o " + out + " & wait)");
    EXPECT_EQ(r.code, 0) << r.output;
    std::ifstream in(out);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const bool from_a = text.find("a.exr") != std::string::npos,
               from_b = text.find("b.exr") != std::string::npos;
    EXPECT_NE(from_a, from_b) << "one writer's file, whole";
    EXPECT_EQ(text.back(), '\n');
    EXPECT_EQ(std::count(text.begin(), text.end(), '{'), std::count(text.begin(), text.end(), '}'));
  }
  for (const auto& e : fs::directory_iterator(d)) {
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
    EXPECT_NE(e.path().filename().string().rfind(".same.json", 0), 0u) << e.path();
  }
}

}  // namespace
