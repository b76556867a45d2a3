#pragma once
// Reading and writing images through OpenImageIO (which stays behind this
// interface). Every image ctfit touches goes through here.

#include <cstdint>
#include <string>
#include <vector>

#include "ctfit/image/image.h"

namespace ctfit {

struct ReadOptions {
  Colorspace colorspace = Colorspace::kAuto;
  // Refuse images with more pixels than this before allocating (a corrupt or
  // hostile header can claim any size). 400 MP covers any camera.
  int64_t max_pixels = 400'000'000;
  // An integer-format pixel is saturated if a channel is >= this fraction of
  // the format's maximum. Float formats: only if `float_saturation` > 0 and a
  // channel reaches it.
  double integer_saturation = 0.999;
  double float_saturation = 0.0;
  // Take pixels in other declared primaries (an EXR's chromaticities, an
  // oiio:ColorSpace such as ACEScg) to linear Rec.709 (primaries.h); masks
  // keep their code values.
  bool convert_primaries = true;
};

// Reads any format OpenImageIO knows (EXR, HDR, PNG, TIFF, JPEG, TGA, ...).
// 1-channel images are grey (copied to RGB); 2 channels are grey + alpha;
// 4 or more use the first three. Throws std::runtime_error "PATH: problem".
Image ReadImage(const std::string& path, const ReadOptions& options = {});

// A mask image: its code values as they are (no sRGB decoding, whatever the
// file's bit depth), so that > 0.5 means inside for every caller.
Image ReadMaskImage(const std::string& path);

struct WriteOptions {
  // For .png/.tif only: 8 (sRGB-encoded) or 16 (linear). .exr/.hdr are float,
  // .tif is float unless bit_depth is 8 or 16 given explicitly; .jpg is 8-bit.
  int bit_depth = 0;  // 0 = the format's default
};

// How an output extension will be encoded.
struct OutputEncoding {
  PixelFormat format;
  bool srgb;  // true: values are sRGB-encoded in the file
};
// Throws std::invalid_argument for extensions ctfit does not write.
OutputEncoding EncodingForPath(const std::string& path, const WriteOptions& options);

// Writes `image` (linear) to `path`, atomically: a temporary file in the same
// folder is written and renamed, so a failure leaves no partial file and an
// existing file untouched. Throws std::runtime_error on failure.
void WriteImage(const std::string& path, const Image& image, const WriteOptions& options = {});

// Writes an 8-bit display picture (3 bytes per pixel, sRGB-encoded, row-major)
// atomically, for overlays and reports. Throws std::runtime_error.
void WriteDisplayImage(const std::string& path,
                       int width,
                       int height,
                       const std::vector<uint8_t>& srgb8);

}  // namespace ctfit
