#include "ctfit/image/image_io.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "../support/run_command.h"
#include "ctfit/image/color.h"
#include "ctfit/image/primaries.h"

namespace ctfit {
namespace {
namespace fs = std::filesystem;

std::string TempPath(const std::string& name) {
  return (fs::temp_directory_path() / ("ctfit_img_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

Image Ramp(int w, int h) {
  Image img(w, h);
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c)
      for (int k = 0; k < 3; ++k)
        img.At(c, r)[k] = float((c + r * w) / double(w * h - 1)) * (k + 1) / 3.0f;
  return img;
}

TEST(Srgb, RoundTripsAndMatchesTheStandardsBreakpoints) {
  EXPECT_NEAR(LinearToSrgb(0.0031308), 0.04045, 1e-6);
  EXPECT_NEAR(SrgbToLinear(0.5), 0.2140411, 1e-6);  // IEC 61966-2-1
  for (double x = 0; x <= 1.0; x += 0.01) EXPECT_NEAR(SrgbToLinear(LinearToSrgb(x)), x, 1e-12);
}

TEST(ImageIo, ExrRoundTripIsExact) {
  const Image img = Ramp(17, 9);
  const std::string p = TempPath("a.exr");
  WriteImage(p, img);
  const Image back = ReadImage(p);
  EXPECT_EQ(back.width, 17);
  EXPECT_EQ(back.source_format, PixelFormat::kFloat);
  EXPECT_EQ(back.decoded_as, Colorspace::kLinear);
  for (size_t i = 0; i < img.rgb.size(); ++i) EXPECT_EQ(back.rgb[i], img.rgb[i]);
}

TEST(ImageIo, Png8IsSrgbEncodedAndDecodedWithinQuantization) {
  const Image img = Ramp(16, 16);
  const std::string p = TempPath("a.png");
  WriteImage(p, img);
  const Image back = ReadImage(p);
  EXPECT_EQ(back.source_format, PixelFormat::kUint8);
  EXPECT_EQ(back.decoded_as, Colorspace::kSrgb);
  for (size_t i = 0; i < img.rgb.size(); ++i) {
    // Half a code value of sRGB, mapped to linear.
    const double v = img.rgb[i];
    const double step =
        std::abs(SrgbToLinear(std::min(1.0, LinearToSrgb(v) + 0.5 / 255)) - v) + 1e-7;
    EXPECT_NEAR(back.rgb[i], v, step);
  }
  // Read as linear on request: the raw code values.
  ReadOptions linear;
  linear.colorspace = Colorspace::kLinear;
  const Image raw = ReadImage(p, linear);
  EXPECT_NEAR(raw.rgb.back(), LinearToSrgb(img.rgb.back()), 0.5 / 255 + 1e-6);
}

TEST(ImageIo, Png16IsLinear) {
  const Image img = Ramp(16, 16);
  const std::string p = TempPath("a16.png");
  WriteOptions w;
  w.bit_depth = 16;
  WriteImage(p, img, w);
  const Image back = ReadImage(p);
  EXPECT_EQ(back.source_format, PixelFormat::kUint16);
  EXPECT_EQ(back.decoded_as, Colorspace::kLinear);
  for (size_t i = 0; i < img.rgb.size(); ++i)
    EXPECT_NEAR(back.rgb[i], img.rgb[i], 0.5 / 65535 + 1e-7);
}

TEST(ImageIo, MarksSaturatedIntegerPixels) {
  Image img(4, 1);
  img.At(2, 0)[1] = 1.0f;
  img.At(3, 0)[0] = 0.5f;
  const std::string p = TempPath("sat.png");
  WriteImage(p, img);
  const Image back = ReadImage(p);
  EXPECT_FALSE(back.IsSaturated(0, 0));
  EXPECT_TRUE(back.IsSaturated(2, 0));
  EXPECT_FALSE(back.IsSaturated(3, 0));
}

TEST(ImageIo, ReportsMissingAndBogusFilesByName) {
  try {
    ReadImage("/nonexistent/x.png");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/x.png"), std::string::npos);
  }
  const std::string p = TempPath("text.png");
  std::ofstream(p) << "this is not a png";
  EXPECT_THROW(ReadImage(p), std::runtime_error);
}

TEST(ImageIo, RefusesImagesAboveThePixelLimitBeforeDecoding) {
  const std::string p = TempPath("big.exr");
  WriteImage(p, Ramp(100, 100));
  ReadOptions o;
  o.max_pixels = 9999;
  EXPECT_THROW(ReadImage(p, o), std::runtime_error);
}

TEST(ImageIo, RejectsUnknownOutputTypes) {
  EXPECT_THROW(WriteImage(TempPath("x.bmpx"), Ramp(2, 2)), std::invalid_argument);
}

// An EXR whose header gives ACEScg's AP1 primaries is read into linear
// Rec.709 by the 3x3 of those primaries, and the image keeps what the file
// said; a mask read from it keeps its code values; Rec.709's own
// chromaticities change nothing.
TEST(ImageIo, ConvertsDeclaredAp1PrimariesToRec709AndRecordsThem) {
  if (ctfit::testing::RunShell("command -v oiiotool").code != 0)
    GTEST_SKIP() << "oiiotool is not installed: no way to tag an EXR's chromaticities";
  const Image img = Ramp(5, 4);
  const std::string plain = TempPath("plain.exr");
  WriteImage(plain, img);
  auto tagged = [&](const std::string& name, const std::string& xy) {
    const std::string out = TempPath(name);
    const auto r = ctfit::testing::RunShell(
        "oiiotool " + plain + " --attrib:type=float[8] chromaticities " + xy + " -o " + out);
    EXPECT_EQ(r.code, 0) << r.output;
    return out;
  };
  const Image aces =
      ReadImage(tagged("ap1.exr", "0.713,0.293,0.165,0.830,0.128,0.044,0.32168,0.33767"));
  EXPECT_EQ(aces.declared_chromaticities,
            (std::vector<double>{0.713, 0.293, 0.165, 0.830, 0.128, 0.044, 0.32168, 0.33767}));
  EXPECT_NE(aces.primaries.find("converted from the file's chromaticities"), std::string::npos)
      << aces.primaries;
  const Eigen::Matrix3d m = ToRec709(kAp1Primaries);
  for (size_t i = 0; i < img.rgb.size() / 3; ++i) {
    const Eigen::Vector3d in(img.rgb[3 * i], img.rgb[3 * i + 1], img.rgb[3 * i + 2]);
    const Eigen::Vector3d want = m * in;
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(aces.rgb[3 * i + c], want[c], 1e-6) << i << "," << c;
  }
  const Image mask = ReadMaskImage(TempPath("ap1.exr"));
  for (size_t i = 0; i < img.rgb.size(); ++i) EXPECT_EQ(mask.rgb[i], img.rgb[i]);
  const Image rec709 =
      ReadImage(tagged("rec709.exr", "0.64,0.33,0.30,0.60,0.15,0.06,0.3127,0.3290"));
  EXPECT_EQ(rec709.primaries, "rec709");
  for (size_t i = 0; i < img.rgb.size(); ++i) EXPECT_EQ(rec709.rgb[i], img.rgb[i]);
  EXPECT_EQ(ReadImage(plain).primaries, "undeclared");
}

}  // namespace
}  // namespace ctfit
