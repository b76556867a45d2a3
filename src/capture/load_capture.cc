// Reading a capture's images and mask: one camera, so one image size; the
// saturation level applied; the mask thresholded to the pixels a fit may use.
#include <stdexcept>

#include "ctfit/capture/capture.h"

namespace ctfit {
namespace {

std::string SizeText(const Image& image) {
  return std::to_string(image.width) + "x" + std::to_string(image.height);
}

// ReadMaskImage keeps the file's code values, so above one half is inside
// whatever the mask's bit depth.
std::shared_ptr<const std::vector<uint8_t>> UsablePixels(const Image& mask) {
  auto use = std::make_shared<std::vector<uint8_t>>(size_t(mask.width) * mask.height);
  for (size_t i = 0; i < use->size(); ++i) (*use)[i] = mask.rgb[3 * i] > 0.5f ? 1 : 0;
  return use;
}

}  // namespace

void MarkSaturatedAbove(double level, Image* image) {
  for (size_t i = 0; i < image->saturated.size(); ++i) {
    const float* p = &image->rgb[3 * i];
    if (p[0] >= level || p[1] >= level || p[2] >= level) image->saturated[i] = 1;
  }
}

Capture LoadCapture(const CaptureSpec& spec, const CaptureFiles& files) {
  if (files.images.empty()) throw std::invalid_argument("LoadCapture: no images");
  Capture capture;
  capture.labels = files.images;
  capture.lights = files.lights;
  capture.intensities = files.intensities;
  capture.mask_path = files.mask;
  for (const std::string& path : files.images)
    capture.images.push_back(std::make_shared<Image>(ReadImage(path, spec.read)));
  const Image& first = *capture.images.front();
  for (size_t k = 1; k < capture.images.size(); ++k) {
    const Image& image = *capture.images[k];
    if (image.width != first.width || image.height != first.height) {
      throw std::runtime_error(files.images[k] + ": is " + SizeText(image) + ", the first image " +
                               SizeText(first) + " (one camera, one sphere)");
    }
  }
  if (spec.saturation > 0) {
    for (const auto& image : capture.images) MarkSaturatedAbove(spec.saturation, image.get());
  }
  if (!files.mask.empty()) {
    auto mask = std::make_shared<Image>(ReadMaskImage(files.mask));
    if (mask->width != first.width || mask->height != first.height) {
      throw std::runtime_error(files.mask + ": mask is " + SizeText(*mask) + ", the images " +
                               SizeText(first));
    }
    capture.mask = UsablePixels(*mask);
    capture.mask_image = std::move(mask);
  }
  return capture;
}

Capture LoadCapture(const CaptureSpec& spec) { return LoadCapture(spec, ResolveCapture(spec)); }

}  // namespace ctfit
