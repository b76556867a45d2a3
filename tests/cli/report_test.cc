// `ctfit fit --report` through the real binary: every image on the pages,
// the legend, the pixels the fit used in their colours, and the light plot.
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <functional>
#include <string>

#include "../support/run_command.h"
#include "ctfit/image/image_io.h"

namespace {
namespace fs = std::filesystem;
using ctfit::testing::RunCtfit;
using Rgb = std::array<int, 3>;

// The report's layout (src/report/fit_report.cc): six 240 px panels, 8 px
// apart; a row is its panels and 44 px of titles and scales; the page ends
// 8 px below the last row.
constexpr int kPanel = 240, kGap = 8, kRowExtra = 44;
int PanelLeft(int p) { return kGap + p * (kPanel + kGap); }
// The colours it draws (RGB): pixels used, lower bounds, the legend's
// "not finite" swatch, the fitted light's dot and the given light's ring.
constexpr Rgb kUsed{60, 170, 60}, kBound{255, 200, 0}, kNotFinite{200, 60, 200};
constexpr Rgb kFittedDot{255, 160, 0}, kGivenRing{80, 200, 255};
constexpr Rgb kCanvas{32, 32, 32};

ctfit::Image ReadCodes(const fs::path& p) {
  ctfit::ReadOptions codes;
  codes.colorspace = ctfit::Colorspace::kLinear;
  return ctfit::ReadImage(p.string(), codes);
}

Rgb At(const ctfit::Image& img, int x, int y) {
  const float* v = img.At(x, y);
  return {int(std::lround(255 * v[0])), int(std::lround(255 * v[1])), int(std::lround(255 * v[2]))};
}

// Pixels of colour `c` in [x0, x1) x [y0, y1).
int Count(const ctfit::Image& img, int x0, int x1, int y0, int y1, const Rgb& c) {
  int n = 0;
  for (int y = std::max(0, y0); y < std::min(img.height, y1); ++y)
    for (int x = x0; x < x1; ++x) n += At(img, x, y) == c;
  return n;
}

// Rows of panels: runs of at least 200 px, down the middle of the pixels-used
// panel, off the canvas colour (titles and legend lines are shorter).
int PanelRows(const ctfit::Image& img) {
  const int x = PanelLeft(3) + kPanel / 2;
  int rows = 0, run = 0;
  for (int y = 0; y < img.height; ++y) {
    run = At(img, x, y) == kCanvas ? 0 : run + 1;
    rows += run == 200;
  }
  return rows;
}

// The last row's panels span [height - 276, height - 36).
int LastRowTop(const ctfit::Image& img) { return img.height - kGap - kRowExtra - kPanel + 16; }

fs::path Dir() {
  const fs::path d = fs::temp_directory_path() / ("ctfit_report_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

// Renders a shiny sphere whose highlight clips in 8 bits, at `image`.
void RenderClipped(const fs::path& image, const std::string& light) {
  ASSERT_EQ(RunCtfit("render -q -o " + image.string() +
                     " --m 0.15 --eta 1.5 --ks 1.5 --kd 0.5,0.3,0.2 --size 64 --light " + light)
                .code,
            0);
}

std::string Light(int k, int of) {
  const double a = 2 * M_PI * k / of;
  char light[64];
  std::snprintf(light, sizeof(light), "%.3f,%.3f,1", 0.5 * std::cos(a), 0.5 * std::sin(a));
  return light;
}

// Twelve pictures of that sphere, each under its own given light: two pages
// hold the twelve rows, the legend shows each colour, the pixels-used panel
// shows the clipped highlight as lower bounds amid the used pixels, and the
// light plot shows the given direction alone.
TEST(Report, ShowsEveryImageTheFitsSelectionAndTheGivenLights) {
  const fs::path d = Dir() / "twelve";
  fs::create_directories(d);
  std::string images, lights;
  for (int k = 0; k < 12; ++k) {
    const fs::path image = d / ("ball" + std::to_string(k + 1) + ".png");
    RenderClipped(image, Light(k, 12));
    images += " " + image.string();
    lights += " --light " + Light(k, 12);
  }
  const auto r = RunCtfit("fit -q" + images + lights + " --circle 32,32,25.6 -o " +
                          (d / "fit.json").string() + " --report " + (d / "report.png").string());
  ASSERT_EQ(r.code, 0) << r.output;
  const ctfit::Image first = ReadCodes(d / "report.png");
  const ctfit::Image second = ReadCodes(d / "report.2.png");
  EXPECT_FALSE(fs::exists(d / "report.3.png"));
  EXPECT_EQ(PanelRows(first), 8);
  EXPECT_EQ(PanelRows(second), 4);
  EXPECT_EQ(first.width, 6 * kPanel + 7 * kGap);

  // The legend, above the first row, has every colour's swatch.
  const int header = first.height - 8 * (kPanel + kRowExtra) - kGap;
  EXPECT_GT(Count(first, 0, first.width, 0, header, kNotFinite), 20);
  EXPECT_GT(Count(first, 0, first.width, 0, header, kBound), 20);

  const int top = LastRowTop(second);
  auto in_panel = [&](int p, const Rgb& c) {
    return Count(second, PanelLeft(p), PanelLeft(p) + kPanel, top, top + kPanel, c);
  };
  EXPECT_GT(in_panel(3, kUsed), 10 * in_panel(3, kBound)) << "the diffuse area is used";
  EXPECT_GT(in_panel(3, kBound), 50) << "the clipped highlight shows as lower bounds";
  EXPECT_GT(in_panel(5, kGivenRing), 10);
  EXPECT_EQ(in_panel(5, kFittedDot), 0);
}

// With --fit-light each plot shows the fitted direction against the given
// one; the residuals are the fit's.
TEST(Report, WithFitLightThePlotShowsFittedAgainstGivenLights) {
  const fs::path d = Dir() / "fitted";
  fs::create_directories(d);
  RenderClipped(d / "a.png", Light(0, 3));
  RenderClipped(d / "b.png", Light(1, 3));
  const auto r =
      RunCtfit("fit -q " + (d / "a.png").string() + " " + (d / "b.png").string() + " --light " +
               Light(0, 3) + " --light " + Light(1, 3) + " --fit-light --circle 32,32,25.6 -o " +
               (d / "fit.json").string() + " --report " + (d / "report.png").string());
  ASSERT_EQ(r.code, 0) << r.output;
  const ctfit::Image page = ReadCodes(d / "report.png");
  EXPECT_EQ(PanelRows(page), 2);
  const int top = LastRowTop(page);
  EXPECT_GT(Count(page, PanelLeft(5), PanelLeft(5) + kPanel, top, top + kPanel, kGivenRing), 10);
  EXPECT_GT(Count(page, PanelLeft(5), PanelLeft(5) + kPanel, top, top + kPanel, kFittedDot), 10);
  // The residual panel shows the fit's own residuals, pixel areas included:
  // the sharp highlight's shoulders are not a ring of strong red (input
  // above fit), as centre samples of the fitted model would make them.
  int strong = 0;
  for (int y = top; y < top + kPanel; ++y) {
    for (int x = PanelLeft(2); x < PanelLeft(2) + kPanel; ++x) {
      const Rgb c = At(page, x, y);
      strong += (c[0] == 255 && c[1] < 80 && c[2] < 80) || (c[2] == 255 && c[1] < 80 && c[0] < 80);
    }
  }
  EXPECT_LT(strong, 600);
}

}  // namespace
