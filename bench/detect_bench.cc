// Sphere detection time against image size, for photographs with and without
// spheres. Prints one table row per image: its size, the spheres found, the
// median of three detections' wall-clock seconds (decoding excluded), the
// CPU seconds and the phases of the median run; for renders also the error of the circle found.
//
// Images: renders of a photo-like sphere (noise, gradient backdrop, written
// and read back as JPEG) at 0.3-24 MP; the ordinary photographs of Debian's
// python3-skimage (no sphere in any) and copies of three of them enlarged
// with cv::resize to 2, 12 and 24 MP; the DiLiGenT and UW captures in
// ../shared/data where present. The first detection of a process builds the
// edge model's tables: the "tables" column shows that cost in the first
// image's first run, which a median of three leaves out (--runs 1 shows it).
//
// Usage: detect_bench [--out DIR] [--data DIR] [--quick]
//   --out   folder for the temporary JPEGs (default /tmp)
//   --data  the shared data folder (default ../shared/data)
//   --quick one run per image and no enlarged copies
//   --runs N  N runs per image (default 3), enlarged copies included
//   --only S  only the images whose row name contains S
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "ctfit/detect/sphere_detector.h"
#include "ctfit/image/image_io.h"
#include "ctfit/render/render_sphere.h"

namespace {
using namespace ctfit;
using Clock = std::chrono::steady_clock;

const char* const kSkimageData = "/usr/lib/python3/dist-packages/skimage/data";
// The photographs among skimage's files (tests/detect/ordinary_photos_test.cc).
const char* const kPhotos[] = {"astronaut.png",
                               "brick.png",
                               "camera.png",
                               "cell.png",
                               "chelsea.png",
                               "clock_motion.png",
                               "coffee.png",
                               "coins.png",
                               "grass.png",
                               "gravel.png",
                               "hubble_deep_field.jpg",
                               "ihc.png",
                               "moon.png",
                               "motorcycle_left.png",
                               "motorcycle_right.png",
                               "page.png",
                               "retina.jpg",
                               "rocket.jpg",
                               "text.png"};
// Enlarged to the sizes a camera gives: a portrait, a textured scene, coins.
const char* const kEnlarged[] = {"astronaut.png", "motorcycle_left.png", "coins.png"};

struct Run {
  double seconds = 0;
  double cpu_seconds = 0;  // all threads'; about the wall time an idle machine would show
  DetectTimings phases;
  std::vector<DetectedSphere> found;
};

// The median of `runs` detections (by wall clock), decoding excluded.
Run MedianRun(const Image& image, int runs) {
  std::vector<Run> all(runs);
  for (Run& r : all) {
    const Clock::time_point t0 = Clock::now();
    const std::clock_t c0 = std::clock();
    r.found = DetectSpheres(image, {}, &r.phases);
    r.cpu_seconds = double(std::clock() - c0) / CLOCKS_PER_SEC;
    r.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  }
  std::sort(
      all.begin(), all.end(), [](const Run& a, const Run& b) { return a.seconds < b.seconds; });
  return all[all.size() / 2];
}

void PrintHeader(const char* title) {
  std::printf("\n%s\n", title);
  std::printf("%-28s %6s %6s %9s %6s | %7s %7s %7s %7s %7s | %10s %10s\n",
              "image",
              "MP",
              "found",
              "detect_s",
              "cpu_s",
              "tables",
              "propose",
              "coarse",
              "refine",
              "shading",
              "centre_err",
              "radius_err");
}

// One row; `truth` gives the error columns (renders only).
void PrintRow(const std::string& name,
              const Image& image,
              const Run& run,
              const Circle* truth = nullptr) {
  double ec = NAN, er = NAN;
  if (truth && !run.found.empty()) {
    const Circle& c = run.found[0].circle;
    ec = std::hypot(c.cx_px - truth->cx_px, c.cy_px - truth->cy_px);
    er = std::abs(c.radius_px - truth->radius_px);
  }
  const DetectTimings& p = run.phases;
  std::printf("%-28s %6.2f %6zu %9.3f %6.3f | %7.3f %7.3f %7.3f %7.3f %7.3f | %10.4f %10.4f\n",
              name.c_str(),
              image.width * double(image.height) / 1e6,
              run.found.size(),
              run.seconds,
              run.cpu_seconds,
              p.tables_s,
              p.proposals_s,
              p.coarse_s,
              p.refine_s,
              p.shading_s,
              ec,
              er);
  std::fflush(stdout);
}

// `image` resized (area-preserving bicubic) to about `megapixels` MP.
Image Enlarged(const Image& image, double megapixels) {
  const double f = std::sqrt(megapixels * 1e6 / (double(image.width) * image.height));
  const cv::Mat src(image.height, image.width, CV_32FC3, const_cast<float*>(image.rgb.data()));
  cv::Mat dst;
  cv::resize(src,
             dst,
             cv::Size(int(std::round(image.width * f)), int(std::round(image.height * f))),
             0,
             0,
             cv::INTER_CUBIC);
  Image out(dst.cols, dst.rows);
  std::memcpy(out.rgb.data(), dst.ptr<float>(), out.rgb.size() * sizeof(float));
  out.decoded_as = image.decoded_as;
  return out;
}

// The --only filter: rows whose name contains it (all if empty).
std::string g_only;
bool Wanted(const std::string& name) { return name.find(g_only) != std::string::npos; }

std::string Base(const std::string& path) { return std::filesystem::path(path).filename(); }

}  // namespace

int main(int argc, char** argv) {
  std::string dir = "/tmp", data = "../shared/data";
  bool quick = false;
  int runs = 3;

  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--out") && i + 1 < argc)
      dir = argv[++i];
    else if (!std::strcmp(argv[i], "--data") && i + 1 < argc)
      data = argv[++i];
    else if (!std::strcmp(argv[i], "--quick"))
      quick = true;
    else if (!std::strcmp(argv[i], "--only") && i + 1 < argc)
      g_only = argv[++i];
  }
  if (quick) runs = 1;

  PrintHeader("Renders with one sphere (JPEG, gradient backdrop)");
  struct Size {
    int w, h;
  };
  const Size sizes[] = {{640, 480}, {1920, 1080}, {4000, 3000}, {6000, 4000}};
  const Material m = Material::Plastic(0.2, 1.5, 0.3, {0.5, 0.35, 0.25}, {0.01, 0.01, 0.01});
  for (const Size& s : sizes) {
    const std::string name = "render " + std::to_string(s.w) + "x" + std::to_string(s.h);
    if (!Wanted(name)) continue;
    RenderOptions o;
    o.width = s.w;
    o.height = s.h;
    o.circle = {0.47 * s.w + 0.3, 0.52 * s.h - 0.2, 0.37 * s.h + 0.4};
    o.light = {-0.4, 0.5, 1.0};
    o.backdrop = Backdrop::kGradient;
    o.noise_sigma = 0.004;
    const std::string path = dir + "/ctfit_detect_bench_" + std::to_string(s.w) + ".jpg";
    WriteImage(path, RenderSphere(m, o));
    const Image image = ReadImage(path);
    std::remove(path.c_str());
    PrintRow(name, image, MedianRun(image, runs), &o.circle);
  }

  if (std::filesystem::exists(kSkimageData)) {
    PrintHeader("Photographs without a sphere (python3-skimage)");
    int false_spheres = 0;
    double slowest = 0;
    for (const char* name : kPhotos) {
      const std::string path = std::string(kSkimageData) + "/" + name;
      if (!std::filesystem::exists(path) || !Wanted(name)) continue;
      const Image image = ReadImage(path);
      const Run run = MedianRun(image, runs);
      false_spheres += int(run.found.size());
      slowest = std::max(slowest, run.seconds);
      PrintRow(name, image, run);
    }
    std::printf("false spheres: %d; slowest: %.3f s\n", false_spheres, slowest);
    if (!quick) {
      PrintHeader("Photographs without a sphere, enlarged (cv::resize, bicubic)");
      for (const char* name : kEnlarged) {
        if (!Wanted(name)) continue;
        const Image original = ReadImage(std::string(kSkimageData) + "/" + name);
        for (const double mp : {2.0, 12.0, 24.0}) {
          const Image image = Enlarged(original, mp);
          char label[64];
          std::snprintf(label, sizeof label, "%s x%.0f MP", name, mp);
          PrintRow(label, image, MedianRun(image, runs));
        }
      }
    }
  } else {
    std::printf("\n%s is absent: no photographs without spheres\n", kSkimageData);
  }

  std::vector<std::string> captures;
  for (const char* sub : {"/diligent_ball/001.png",
                          "/diligent_ball/049.png",
                          "/uw_gray_chrome/gray/gray.0.tga",
                          "/uw_gray_chrome/gray/gray.5.tga",
                          "/uw_gray_chrome/chrome/chrome.0.tga",
                          "/uw_gray_chrome/chrome/chrome.5.tga"}) {
    if (std::filesystem::exists(data + sub)) captures.push_back(data + sub);
  }
  if (!captures.empty()) {
    PrintHeader("Real captures with one sphere (../shared/data)");
    for (const std::string& path : captures) {
      const std::string name = Base(std::filesystem::path(path).parent_path()) + "/" + Base(path);
      if (!Wanted(name)) continue;
      const Image image = ReadImage(path);
      PrintRow(name, image, MedianRun(image, runs));
    }
  } else {
    std::printf("\n%s holds no DiLiGenT or UW captures\n", data.c_str());
  }
  return 0;
}
