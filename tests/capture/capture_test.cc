// Capture loading: a DiLiGenT-layout folder written here, read back with its
// lights, intensities and mask; bad inputs fail naming the file.
#include "ctfit/capture/capture.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "../support/test_scenes.h"
#include "ctfit/capture/capture_observations.h"

namespace ctfit {
namespace {
namespace fs = std::filesystem;

void WriteText(const fs::path& path, const std::string& text) { std::ofstream(path) << text; }

Image Flat(int width, int height, float value) {
  Image image(width, height);
  std::fill(image.rgb.begin(), image.rgb.end(), value);
  return image;
}

// Two 64 x 48 pictures, two lights, intensities and a mask whose left half
// is usable: the layout `ctfit fit --dataset` reads.
fs::path WriteDataset(const std::string& name) {
  const fs::path dir = fs::path(testing::TempPath("capture_" + name));
  fs::remove_all(dir);
  fs::create_directories(dir);
  WriteImage((dir / "a.exr").string(), Flat(64, 48, 0.25f));
  WriteImage((dir / "b.exr").string(), Flat(64, 48, 0.75f));
  Image mask = Flat(64, 48, 0.0f);
  for (int row = 0; row < 48; ++row) {
    for (int col = 0; col < 32; ++col) std::fill_n(mask.At(col, row), 3, 1.0f);
  }
  WriteImage((dir / "mask.png").string(), mask);
  WriteText(dir / "filenames.txt", "a.exr\nb.exr\n");
  WriteText(dir / "light_directions.txt", "0 0 1\n0.6 0 0.8\n");
  WriteText(dir / "light_intensities.txt", "1 1 1\n0.5 0.8 1.2\n");
  return dir;
}

// The message of the std::exception `body` throws, "" if none.
template <typename Body>
std::string ErrorOf(Body body) {
  try {
    body();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(Capture, LoadsADiLiGenTLayoutFolderWithItsLightsIntensitiesAndMask) {
  const fs::path dir = WriteDataset("layout");
  CaptureSpec spec;
  spec.dataset = dir.string();
  const Capture c = LoadCapture(spec);
  ASSERT_EQ(c.images.size(), 2u);
  EXPECT_EQ(c.labels[1], (dir / "b.exr").string());
  EXPECT_EQ(c.images[0]->width, 64);
  EXPECT_FLOAT_EQ(c.images[1]->rgb[0], 0.75f);
  ASSERT_EQ(c.lights.size(), 2u);
  EXPECT_TRUE(c.lights[1].isApprox(Eigen::Vector3d(0.6, 0.0, 0.8)));
  ASSERT_EQ(c.intensities.size(), 2u);
  EXPECT_TRUE(c.intensities[1].isApprox(Eigen::Vector3d(0.5, 0.8, 1.2)));
  EXPECT_EQ(c.mask_path, (dir / "mask.png").string());
  ASSERT_TRUE(c.mask && c.mask_image);
  EXPECT_EQ((*c.mask)[10 * 64 + 5], 1);
  EXPECT_EQ((*c.mask)[10 * 64 + 40], 0);
}

TEST(Capture, GivenFilesWinOverTheFolderAndAGivenCircleDropsItsMask) {
  const fs::path dir = WriteDataset("override");
  WriteText(dir / "other_lights.txt", "0 0.6 0.8\n0 -0.6 0.8\n");
  CaptureSpec spec;
  spec.dataset = dir.string();
  spec.lights_file = (dir / "other_lights.txt").string();
  spec.dataset_mask = false;
  const CaptureFiles files = ResolveCapture(spec);
  EXPECT_TRUE(files.lights[0].isApprox(Eigen::Vector3d(0.0, 0.6, 0.8)));
  EXPECT_TRUE(files.mask.empty());
  EXPECT_EQ(LoadCapture(spec, files).mask, nullptr);
}

TEST(Capture, OneGivenDirectionLightsEveryImage) {
  const fs::path dir = WriteDataset("one_light");
  CaptureSpec spec;
  spec.images = {(dir / "a.exr").string(), (dir / "b.exr").string()};
  spec.lights = {Eigen::Vector3d(0.3, 0.4, 1.0)};
  const CaptureFiles files = ResolveCapture(spec);
  ASSERT_EQ(files.lights.size(), 2u);
  EXPECT_EQ(files.lights[1], spec.lights[0]);
  EXPECT_TRUE(files.intensities.empty());
  spec.lights.push_back({0.0, 0.0, 1.0});
  spec.lights.push_back({0.0, 1.0, 1.0});
  EXPECT_THROW(ResolveCapture(spec), std::invalid_argument);
  spec.lights.clear();
  EXPECT_THROW(ResolveCapture(spec), std::invalid_argument);
  spec.lights_optional = true;
  EXPECT_TRUE(ResolveCapture(spec).lights.empty());
}

TEST(Capture, AMissingFileIsNamed) {
  const fs::path dir = WriteDataset("missing");
  fs::remove(dir / "light_directions.txt");
  CaptureSpec spec;
  spec.dataset = dir.string();
  EXPECT_NE(ErrorOf([&] { ResolveCapture(spec); }).find("light_directions.txt"), std::string::npos);
  CaptureSpec image;
  image.images = {(dir / "nowhere.exr").string()};
  image.lights = {Eigen::Vector3d(0.0, 0.0, 1.0)};
  EXPECT_NE(ErrorOf([&] { LoadCapture(image); }).find("nowhere.exr"), std::string::npos);
}

TEST(Capture, AnImageOrMaskOfAnotherSizeIsNamed) {
  const fs::path dir = WriteDataset("sizes");
  WriteImage((dir / "small.exr").string(), Flat(32, 48, 0.5f));
  CaptureSpec spec;
  spec.images = {(dir / "a.exr").string(), (dir / "small.exr").string()};
  spec.lights = {Eigen::Vector3d(0.0, 0.0, 1.0)};
  const std::string image_error = ErrorOf([&] { LoadCapture(spec); });
  EXPECT_NE(image_error.find("small.exr"), std::string::npos) << image_error;
  EXPECT_NE(image_error.find("32x48"), std::string::npos) << image_error;
  spec.images = {(dir / "a.exr").string()};
  spec.mask = (dir / "small.exr").string();
  const std::string mask_error = ErrorOf([&] { LoadCapture(spec); });
  EXPECT_NE(mask_error.find("small.exr: mask is 32x48"), std::string::npos) << mask_error;
}

TEST(Capture, BadLightsAndIntensitiesAreNamed) {
  const fs::path dir = WriteDataset("bad_lines");
  WriteText(dir / "light_intensities.txt", "1 1 1\n0 1 1\n");
  CaptureSpec spec;
  spec.dataset = dir.string();
  EXPECT_NE(ErrorOf([&] { ResolveCapture(spec); }).find("light_intensities.txt: intensity 2"),
            std::string::npos);
  WriteText(dir / "light_directions.txt", "0 0 1\n0 0 -1\n");
  EXPECT_NE(ErrorOf([&] { ResolveCapture(spec); }).find("light_directions.txt: light 2"),
            std::string::npos);
  WriteText(dir / "light_directions.txt", "0 0 1\n");
  EXPECT_NE(ErrorOf([&] { ResolveCapture(spec); }).find("1 light directions for 2 images"),
            std::string::npos);
}

TEST(Capture, ASaturationLevelMarksPixelsAtOrAboveIt) {
  const fs::path dir = WriteDataset("saturation");
  CaptureSpec spec;
  spec.dataset = dir.string();
  spec.saturation = 0.5;
  const Capture c = LoadCapture(spec);
  EXPECT_EQ(c.images[0]->saturated[0], 0);
  EXPECT_EQ(c.images[1]->saturated[0], 1);
}

TEST(Capture, BecomesObservationsWithItsLightsIntensitiesAndMask) {
  const fs::path dir = WriteDataset("observations");
  CaptureSpec spec;
  spec.dataset = dir.string();
  const Capture c = LoadCapture(spec);
  DetectedSphere circle;
  circle.circle = {32.0, 24.0, 20.0};
  circle.circle_covariance = Eigen::Matrix3d::Identity() * 0.01;
  const std::vector<Observation> o = CaptureObservations(c, {circle, circle}, {});
  ASSERT_EQ(o.size(), 2u);
  EXPECT_EQ(o[1].label, c.labels[1]);
  EXPECT_EQ(o[1].light, c.lights[1]);
  EXPECT_EQ(o[1].intensity, c.intensities[1]);
  EXPECT_EQ(o[1].mask, c.mask);
  EXPECT_EQ(o[1].sphere_covariance, circle.circle_covariance);
  ObservationOptions given_sigma;
  given_sigma.circle_sigma_px = 0.5;
  EXPECT_EQ(CaptureObservations(c, {circle, circle}, given_sigma)[0].sphere_covariance,
            Eigen::Matrix3d(Eigen::Matrix3d::Identity() * 0.25));
  EXPECT_THROW(CaptureObservations(c, {circle}, {}), std::invalid_argument);
}

TEST(Capture, FittedLightsStartFromThePictureAndKeepTheGivenOnesForComparison) {
  const Material m = testing::MakeMaterial(0.2, 1.5, 0.5, {0.4, 0.4, 0.4});
  RenderOptions scene;
  scene.light = {0.3, 0.4, 1.0};
  const std::string path = testing::TempPath("capture_fit_light.exr");
  WriteImage(path, RenderSphere(m, scene));
  CaptureSpec spec;
  spec.images = {path};
  spec.lights = {scene.light};
  const Capture c = LoadCapture(spec);
  DetectedSphere circle;
  circle.circle = scene.circle;
  ObservationOptions fit;
  fit.fit_lights = true;
  const Observation o = CaptureObservations(c, {circle}, fit)[0];
  ASSERT_TRUE(o.given_light);
  EXPECT_TRUE(o.given_light->isApprox(scene.light.normalized()));
  EXPECT_NE(o.light_source, "given");
  EXPECT_LT(AngleBetweenDegrees(o.light, scene.light), 10.0);
}

}  // namespace
}  // namespace ctfit
