// No sphere in ordinary photographs: Debian's python3-skimage sample
// pictures (and matplotlib's portrait) hold coins, eyes, dials, wheels, a
// retina's round field and a cup's rim, but no sphere. Skips, saying why,
// where those packages are absent (scripts/setup installs them).
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

#include "ctfit/detect/sphere_detector.h"
#include "ctfit/image/image_io.h"

namespace ctfit {
namespace {

const char* const kSkimageData = "/usr/lib/python3/dist-packages/skimage/data";

// The photographs among the folder's files (the rest are synthetic test
// patterns, palettes and multi-page TIFFs).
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

TEST(OrdinaryPhotos, NoPhotographWithoutASphereReportsOne) {
  if (!std::filesystem::exists(kSkimageData)) {
    GTEST_SKIP() << kSkimageData << " is absent (install python3-skimage: scripts/setup)";
  }
  std::vector<std::string> paths;
  for (const char* name : kPhotos) paths.push_back(std::string(kSkimageData) + "/" + name);
  const std::string hopper = "/usr/share/matplotlib/mpl-data/sample_data/grace_hopper.jpg";
  if (std::filesystem::exists(hopper)) paths.push_back(hopper);
  int false_spheres = 0;
  for (const std::string& path : paths) {
    ASSERT_TRUE(std::filesystem::exists(path)) << path;
    const Image image = ReadImage(path);
    const auto t0 = std::chrono::steady_clock::now();
    const auto found = DetectSpheres(image);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("%-22s %5dx%-5d %zu found in %.2f s",
                std::filesystem::path(path).filename().c_str(),
                image.width,
                image.height,
                found.size(),
                seconds);
    for (const DetectedSphere& s : found) {
      std::printf("  (%.1f, %.1f) r %.1f confidence %.2f",
                  s.circle.cx_px,
                  s.circle.cy_px,
                  s.circle.radius_px,
                  s.confidence);
    }
    std::printf("\n");
    false_spheres += int(found.size());
    EXPECT_TRUE(found.empty()) << path;
  }
  std::printf("%d false spheres in %zu photographs\n", false_spheres, paths.size());
  EXPECT_GE(paths.size(), 15u);
}

}  // namespace
}  // namespace ctfit
