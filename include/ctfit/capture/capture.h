#pragma once
// A capture: the pictures of one sphere taken by one camera, each under its
// own light, with the light directions, intensities and mask that come with
// them, read from files (image lists or a DiLiGenT-layout folder).

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "ctfit/image/image.h"
#include "ctfit/image/image_io.h"

namespace ctfit {

// Where a capture's files are, and how to read them.
struct CaptureSpec {
  std::vector<std::string> images;  // one picture per light
  // A DiLiGenT-layout folder, instead of `images`: filenames.txt (the images,
  // one per line), light_directions.txt, and optionally light_intensities.txt
  // and mask.png. Explicit lights_file, intensities_file and mask win.
  std::string dataset;
  bool dataset_mask = true;  // false: ignore the folder's mask.png (the circle is given)
  // Directions toward the light, camera frame: one for all images or one per
  // image; or a file of one "x y z" line per image. Not both.
  std::vector<Eigen::Vector3d> lights;
  std::string lights_label = "light";  // what `lights` are called in messages
  std::string lights_file;
  bool lights_optional = false;  // true where the fit finds the lights itself
  std::string intensities_file;  // one "r g b" line per image; none: all 1
  std::string mask;              // a mask image: only pixels > 0.5 in it are used
  ReadOptions read;
  // > 0: also treat pixels with any channel at or above this linear value as
  // clipped, for sensors that clip below the format's maximum.
  double saturation = 0.0;
};

// What a capture consists of, from its small text files; no image is decoded
// yet, so a caller can check its outputs against these inputs first.
struct CaptureFiles {
  std::vector<std::string> images;
  std::vector<Eigen::Vector3d> lights;       // one per image, nonzero; empty: none given
  std::vector<Eigen::Vector3d> intensities;  // one per image, positive; empty: all 1
  std::string mask;                          // empty: none
  // What may be wrong but does not stop the fit (lights named for other images).
  std::vector<std::string> warnings;
};

// A capture read into memory.
struct Capture {
  std::vector<std::string> labels;             // each image's path, for messages and the JSON
  std::vector<std::shared_ptr<Image>> images;  // all of one size
  std::vector<Eigen::Vector3d> lights;         // as in CaptureFiles
  std::vector<Eigen::Vector3d> intensities;    // as in CaptureFiles
  std::string mask_path;                       // empty: no mask
  std::shared_ptr<const Image> mask_image;     // the mask as read (its boundary gives a circle)
  // 1 where a pixel may be used, row-major, the images' size; null: all.
  std::shared_ptr<const std::vector<uint8_t>> mask;
};

// Resolves the dataset folder and reads the lights and intensities files.
// Throws std::invalid_argument for contradictory or missing sources and
// unusable directions, std::runtime_error "FILE: problem" for bad files.
CaptureFiles ResolveCapture(const CaptureSpec& spec);

// Reads the images and the mask of `files` (as ResolveCapture gave them for
// `spec`), marks saturation and thresholds the mask. Throws
// std::runtime_error naming the file that cannot be read or whose size
// differs from the first image's.
Capture LoadCapture(const CaptureSpec& spec, const CaptureFiles& files);
Capture LoadCapture(const CaptureSpec& spec);

// Marks pixels with any channel at or above `level` (linear) as saturated.
void MarkSaturatedAbove(double level, Image* image);

}  // namespace ctfit
