// Sphere detection time against image size: renders a photo-like sphere
// (8-bit-like noise, gradient backdrop), then times reading it back as a JPEG
// and detecting it. Prints one table row per size.
//
// Usage: detect_bench [--out DIR]   (DIR for the temporary JPEGs, default /tmp)
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

#include "ctfit/detect/sphere_detector.h"
#include "ctfit/image/image_io.h"
#include "ctfit/render/render_sphere.h"

namespace {
using Clock = std::chrono::steady_clock;
double Seconds(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}
}  // namespace

int main(int argc, char** argv) {
  using namespace ctfit;
  std::string dir = "/tmp";
  for (int i = 1; i + 1 < argc; i += 2)
    if (!std::strcmp(argv[i], "--out")) dir = argv[i + 1];
  struct Size {
    int w, h;
  };
  const Size sizes[] = {{640, 480}, {1920, 1080}, {4000, 3000}, {6000, 4000}};
  const Material m = Material::Plastic(0.2, 1.5, 0.3, {0.5, 0.35, 0.25}, {0.01, 0.01, 0.01});
  std::printf("%-10s %6s %8s %9s %9s %10s %10s\n",
              "image",
              "MP",
              "radius",
              "read_s",
              "detect_s",
              "centre_err",
              "radius_err");
  for (const Size& s : sizes) {
    RenderOptions o;
    o.width = s.w;
    o.height = s.h;
    o.circle = {0.47 * s.w + 0.3, 0.52 * s.h - 0.2, 0.37 * s.h + 0.4};
    o.light = {-0.4, 0.5, 1.0};
    o.backdrop = Backdrop::kGradient;
    o.noise_sigma = 0.004;
    const std::string path = dir + "/ctfit_detect_bench_" + std::to_string(s.w) + ".jpg";
    WriteImage(path, RenderSphere(m, o));
    const Clock::time_point t0 = Clock::now();
    const Image image = ReadImage(path);
    const double read_s = Seconds(t0);
    const Clock::time_point t1 = Clock::now();
    const auto found = DetectSpheres(image);
    const double detect_s = Seconds(t1);
    const double ec = found.empty() ? NAN
                                    : std::hypot(found[0].circle.cx_px - o.circle.cx_px,
                                                 found[0].circle.cy_px - o.circle.cy_px);
    const double er =
        found.empty() ? NAN : std::abs(found[0].circle.radius_px - o.circle.radius_px);
    std::printf("%-10s %6.1f %8.1f %9.3f %9.3f %10.4f %10.4f\n",
                (std::to_string(s.w) + "x" + std::to_string(s.h)).c_str(),
                s.w * double(s.h) / 1e6,
                o.circle.radius_px,
                read_s,
                detect_s,
                ec,
                er);
    std::fflush(stdout);
    std::remove(path.c_str());
  }
  return 0;
}
