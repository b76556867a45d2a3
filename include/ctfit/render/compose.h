#pragma once
// Pictures for a person to look at: linear images tone-mapped to 8-bit sRGB
// and laid out side by side, for previews that compare a render with a photo.

#include <cstdint>
#include <vector>

#include "ctfit/image/image.h"

namespace ctfit {

// 8-bit sRGB-encoded RGB, 3 bytes per pixel, row-major (WriteDisplayImage's input).
struct DisplayImage {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> rgb;
};

// `image` / white, tone-mapped (ToneMapToSrgb8); `white` as AutoExposureWhite gives it.
DisplayImage ToDisplay(const Image& image, double white);

// The panels left to right, `gap_px` white columns between them. Throws
// std::invalid_argument unless there is a panel and all have one height.
DisplayImage SideBySide(const std::vector<DisplayImage>& panels, int gap_px = 4);

}  // namespace ctfit
