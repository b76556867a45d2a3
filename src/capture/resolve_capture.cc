// Which files make a capture: image lists or a DiLiGenT-layout folder, and
// the light directions and intensities read from their text files.
#include <filesystem>
#include <stdexcept>

#include "ctfit/capture/capture.h"
#include "ctfit/geometry/sphere.h"
#include "ctfit/util/vectors_file.h"

namespace ctfit {
namespace {

// The folder's files, where the spec does not name its own.
void ApplyDataset(const CaptureSpec& spec,
                  CaptureFiles* files,
                  std::string* lights_file,
                  std::string* intensities_file) {
  if (!files->images.empty()) {
    throw std::invalid_argument("dataset " + spec.dataset + ": give images or a dataset, not both");
  }
  const std::filesystem::path dir(spec.dataset);
  for (const std::string& name : ReadLines((dir / "filenames.txt").string()))
    files->images.push_back((dir / name).string());
  if (lights_file->empty()) *lights_file = (dir / "light_directions.txt").string();
  if (intensities_file->empty() && std::filesystem::exists(dir / "light_intensities.txt"))
    *intensities_file = (dir / "light_intensities.txt").string();
  if (files->mask.empty() && spec.dataset_mask && std::filesystem::exists(dir / "mask.png"))
    files->mask = (dir / "mask.png").string();
}

// One direction per image, from the file or the spec's list (one for all, or
// one each); none if the fit finds them and none are given.
std::vector<Eigen::Vector3d> GatherLights(const CaptureSpec& spec,
                                          const std::string& lights_file,
                                          size_t images) {
  if (!lights_file.empty()) {
    if (!spec.lights.empty()) {
      throw std::invalid_argument(spec.lights_label + " and " + lights_file +
                                  ": give directions or a lights file, not both");
    }
    std::vector<Eigen::Vector3d> lights = ReadVectorsFile(lights_file);
    if (lights.size() != images) {
      throw std::runtime_error(lights_file + ": " + std::to_string(lights.size()) +
                               " light directions for " + std::to_string(images) + " images");
    }
    return lights;
  }
  if (spec.lights.empty()) {
    if (spec.lights_optional) return {};
    throw std::invalid_argument("no light directions: give " + spec.lights_label +
                                " or a lights file (or fit the lights)");
  }
  if (spec.lights.size() != 1 && spec.lights.size() != images) {
    throw std::invalid_argument(
        spec.lights_label + ": give one direction for all images or one per image (" +
        std::to_string(images) + " images, " + std::to_string(spec.lights.size()) + " lights)");
  }
  if (spec.lights.size() == 1) return std::vector<Eigen::Vector3d>(images, spec.lights[0]);
  return spec.lights;
}

// A light straight behind the sphere lights only the half the camera cannot
// see: no pixel would carry its specular or diffuse term.
void CheckLights(const std::vector<Eigen::Vector3d>& lights,
                 const std::string& lights_file,
                 const std::string& lights_label) {
  for (size_t k = 0; k < lights.size(); ++k) {
    const std::string what =
        lights_file.empty() ? lights_label : lights_file + ": light " + std::to_string(k + 1);
    NormalizedDirection(lights[k], what.c_str());
    if (lights[k].head<2>().norm() < 1e-12 && lights[k].z() < 0) {
      throw std::invalid_argument(
          what + " points straight away from the camera; nothing it lights is visible");
    }
  }
}

std::vector<Eigen::Vector3d> ReadIntensities(const std::string& path, size_t images) {
  std::vector<Eigen::Vector3d> intensities = ReadVectorsFile(path);
  if (intensities.size() != images) {
    throw std::runtime_error(path + ": " + std::to_string(intensities.size()) +
                             " intensities for " + std::to_string(images) + " images");
  }
  for (size_t k = 0; k < intensities.size(); ++k) {
    if (!(intensities[k].array() > 0).all()) {
      throw std::runtime_error(path + ": intensity " + std::to_string(k + 1) + " is not positive");
    }
  }
  return intensities;
}

// Where the lights file names the image of each line (as `ctfit lights`
// writes it) and the images given are others or in another order, a warning:
// a shell glob puts 10 before 2, which pairs lights with the wrong images.
std::vector<std::string> PairingWarnings(const std::string& lights_file,
                                         const std::vector<std::string>& images) {
  const std::vector<std::string> names = ReadVectorsFileWithComments(lights_file).comments;
  size_t mismatches = 0, first = 0;
  for (size_t k = 0; k < names.size() && k < images.size(); ++k) {
    const std::string image_name = std::filesystem::path(images[k]).filename().string();
    if (names[k].empty() || names[k] == image_name) continue;
    if (mismatches++ == 0) first = k;
  }
  if (mismatches == 0) return {};
  return {lights_file + ": light " + std::to_string(first + 1) + " is for " + names[first] +
          " but image " + std::to_string(first + 1) + " is " +
          std::filesystem::path(images[first]).filename().string() + " (" +
          std::to_string(mismatches) +
          " such lines): give the images in the file's order, or the lights may be paired with "
          "the wrong images"};
}

}  // namespace

CaptureFiles ResolveCapture(const CaptureSpec& spec) {
  CaptureFiles files;
  files.images = spec.images;
  files.mask = spec.mask;
  std::string lights_file = spec.lights_file, intensities_file = spec.intensities_file;
  if (!spec.dataset.empty()) ApplyDataset(spec, &files, &lights_file, &intensities_file);
  if (files.images.empty())
    throw std::invalid_argument("no images: give image files or a dataset folder");
  files.lights = GatherLights(spec, lights_file, files.images.size());
  CheckLights(files.lights, lights_file, spec.lights_label);
  if (!lights_file.empty()) files.warnings = PairingWarnings(lights_file, files.images);
  if (!intensities_file.empty())
    files.intensities = ReadIntensities(intensities_file, files.images.size());
  return files;
}

}  // namespace ctfit
