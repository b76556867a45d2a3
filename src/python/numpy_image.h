#pragma once
// numpy arrays as ctfit images: H x W x C (C = 1, 3 or 4; or H x W grey)
// float32, uint8 or uint16, decoded as ReadImage decodes files of that
// format, so a picture fits alike from memory and from its file.

#include <pybind11/numpy.h>

#include <memory>

#include "ctfit/image/image.h"
#include "ctfit/image/image_io.h"

namespace ctfit::python {

// The array as an Image. A C-contiguous H x W x 3 float32 array taken as
// linear (colorspace auto or linear) is used in place, not copied: the
// Image's pixels point into it and hold a reference to it. Throws
// UsageError for an unsupported shape or type.
std::shared_ptr<Image> ImageFromArray(const pybind11::array& array,
                                      const ReadOptions& options,
                                      const std::string& label);

// A mask array (H x W, or H x W x C: its first channel) as the fit's usable
// pixels and as the image SphereFromMask reads.
std::shared_ptr<Image> MaskFromArray(const pybind11::array& array, const std::string& label);

// An Image's pixels as a new H x W x 3 float32 array.
pybind11::array_t<float> ArrayFromImage(const Image& image);

}  // namespace ctfit::python
