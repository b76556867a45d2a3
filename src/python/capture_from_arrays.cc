// Arrays into a Capture: one size for all images, one light and intensity
// per image, the mask's usable pixels.
#include "capture_from_arrays.h"

#include "ctfit/app/errors.h"
#include "numpy_image.h"

namespace ctfit::python {
namespace {

namespace py = pybind11;

// Rows of three from a 3-vector (one for all) or an N x 3 array.
std::vector<Eigen::Vector3d> Rows(const py::array& a, size_t n, const std::string& name) {
  const py::array_t<double, py::array::c_style | py::array::forcecast> v(a);
  const bool one = v.ndim() == 1 && v.shape(0) == 3;
  if (!one && !(v.ndim() == 2 && v.shape(1) == 3 && size_t(v.shape(0)) == n))
    throw UsageError(name + ": expected 3 values or " + std::to_string(n) +
                     " rows of 3 (one per image)");
  std::vector<Eigen::Vector3d> rows;
  for (size_t k = 0; k < n; ++k) {
    const double* p = v.data() + (one ? 0 : 3 * k);
    rows.emplace_back(p[0], p[1], p[2]);
    if (!rows.back().allFinite()) throw UsageError(name + ": values must be finite");
  }
  return rows;
}

std::string Label(size_t k) { return "images[" + std::to_string(k) + "]"; }

}  // namespace

Capture CaptureFromArrays(const FitJobOptions& job,
                          const std::vector<py::array>& images,
                          const std::optional<py::array>& lights,
                          const std::optional<py::array>& intensities,
                          const std::optional<py::array>& mask) {
  if (images.empty()) throw UsageError("images: none given");
  ReadOptions read;
  read.colorspace = ParseColorspace(job.colorspace);
  Capture capture;
  for (size_t k = 0; k < images.size(); ++k) {
    capture.labels.push_back(Label(k));
    capture.images.push_back(ImageFromArray(images[k], read, Label(k)));
    const Image& first = *capture.images.front();
    if (capture.images.back()->width != first.width ||
        capture.images.back()->height != first.height)
      throw UsageError(Label(k) + ": not the size of images[0] (one camera, one sphere)");
    if (job.saturation > 0) MarkSaturatedAbove(job.saturation, capture.images.back().get());
  }
  if (lights) {
    capture.lights = Rows(*lights, images.size(), "lights");
    for (const Eigen::Vector3d& l : capture.lights)
      if (l.norm() == 0.0) throw UsageError("lights: a direction is zero");
  } else if (!job.fit_light) {
    throw UsageError(
        "lights: required (one direction toward the light, or one per image), "
        "unless fit_light=True");
  }
  if (intensities) {
    capture.intensities = Rows(*intensities, images.size(), "intensities");
    for (const Eigen::Vector3d& i : capture.intensities)
      if (!(i.minCoeff() > 0.0)) throw UsageError("intensities: must be positive");
  }
  if (mask) {
    auto m = MaskFromArray(*mask, "mask");
    const Image& first = *capture.images.front();
    if (m->width != first.width || m->height != first.height)
      throw UsageError("mask: not the size of the images");
    auto use = std::make_shared<std::vector<uint8_t>>(size_t(m->width) * m->height);
    for (size_t i = 0; i < use->size(); ++i) (*use)[i] = m->rgb[3 * i] > 0.5f ? 1 : 0;
    capture.mask = use;
    capture.mask_path = "mask";
    capture.mask_image = m;
  }
  return capture;
}

}  // namespace ctfit::python
