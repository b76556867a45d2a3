#pragma once
// An RGB image in linear floating point, as every part of ctfit after the
// reader sees it, with the facts about its source file a fit needs.

#include <cstdint>
#include <string>
#include <vector>

#include "ctfit/image/pixel_allocator.h"
#include "ctfit/util/huge_pages.h"

namespace ctfit {

// How the file stored its pixels.
enum class PixelFormat { kUint8, kUint16, kHalf, kFloat, kOther };

// How pixel values were turned into linear light.
enum class Colorspace {
  kAuto,    // 8-bit: sRGB; 16-bit, half, float: already linear
  kSrgb,    // decode the sRGB transfer function
  kLinear,  // take values as they are (integer formats scaled to [0, 1])
};

const char* ColorspaceName(Colorspace c);
// "auto", "srgb" or "linear"; throws std::invalid_argument otherwise.
Colorspace ParseColorspace(const std::string& name);
const char* PixelFormatName(PixelFormat f);

// An image's pixel values; its allocator can adopt a caller's buffer
// (pixel_allocator.h).
using PixelVector = std::vector<float, PixelAllocator<float>>;

struct Image {
  int width = 0;
  int height = 0;
  // Row-major, row 0 at the top, 3 floats (R, G, B) per pixel, linear light.
  PixelVector rgb;
  // 1 where any channel of the source pixel reached the saturation threshold
  // (a clipped highlight); such pixels carry no usable value.
  std::vector<uint8_t> saturated;

  std::string path;  // source file, "" if made in memory
  PixelFormat source_format = PixelFormat::kFloat;
  int source_channels = 3;
  Colorspace decoded_as = Colorspace::kLinear;  // never kAuto once read
  // What the file's header said of its colour space, as OpenImageIO reports
  // it: oiio:ColorSpace ("" if none) and the chromaticities, CIE xy of R, G,
  // B and white in OpenEXR's order (empty if none).
  std::string declared_colorspace;
  std::vector<double> declared_chromaticities;
  // What the reader did about the primaries: "rec709" (declared as
  // Rec.709's), "undeclared" (taken as Rec.709's), or "converted from ... to
  // linear Rec.709" (docs/conventions.md, "Colour").
  std::string primaries = "undeclared";

  Image() = default;
  Image(int w, int h) : width(w), height(h) {
    AssignOnHugePages(&rgb, size_t(w) * h * 3, 0.0f);
    AssignOnHugePages(&saturated, size_t(w) * h, uint8_t(0));
  }

  size_t PixelIndex(int col, int row) const { return size_t(row) * width + col; }
  float* At(int col, int row) { return &rgb[PixelIndex(col, row) * 3]; }
  const float* At(int col, int row) const { return &rgb[PixelIndex(col, row) * 3]; }
  bool IsSaturated(int col, int row) const { return saturated[PixelIndex(col, row)] != 0; }
};

}  // namespace ctfit
