#pragma once
// Display copies of linear images: for overlays and reports a person looks at.

#include <cstdint>
#include <vector>

#include "ctfit/image/image.h"

namespace ctfit {

// The linear level mapped to display white: the 99.5th percentile of the
// luminance, so a few clipped highlight pixels do not darken the picture.
double AutoExposureWhite(const Image& image);

// 8-bit sRGB-encoded RGB (3 bytes per pixel, row-major) of image / white.
std::vector<uint8_t> ToneMapToSrgb8(const Image& image, double white);

}  // namespace ctfit
