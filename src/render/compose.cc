// Display pictures: tone mapping with a given white, and panels side by side.
#include "ctfit/render/compose.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "ctfit/image/tone_map.h"

namespace ctfit {

DisplayImage ToDisplay(const Image& image, double white) {
  return {image.width, image.height, ToneMapToSrgb8(image, white)};
}

DisplayImage SideBySide(const std::vector<DisplayImage>& panels, int gap_px) {
  if (panels.empty()) throw std::invalid_argument("SideBySide: no panels");
  if (gap_px < 0) throw std::invalid_argument("SideBySide: gap " + std::to_string(gap_px) + " px");
  DisplayImage out;
  out.height = panels.front().height;
  for (const DisplayImage& p : panels) {
    if (p.height != out.height) {
      throw std::invalid_argument("SideBySide: panels of heights " + std::to_string(out.height) +
                                  " and " + std::to_string(p.height) + " px");
    }
    if (p.width < 0 || p.rgb.size() != size_t(p.width) * p.height * 3)
      throw std::invalid_argument("SideBySide: a panel's pixels do not match its size");
    out.width += p.width;
  }
  out.width += gap_px * int(panels.size() - 1);
  out.rgb.assign(size_t(out.width) * out.height * 3, 255);
  size_t left = 0;  // first column of the panel, in bytes from the row's start
  for (const DisplayImage& p : panels) {
    const size_t row_bytes = size_t(p.width) * 3;
    for (int row = 0; row < p.height && row_bytes > 0; ++row) {
      std::copy_n(&p.rgb[row * row_bytes], row_bytes, &out.rgb[size_t(row) * out.width * 3 + left]);
    }
    left += row_bytes + size_t(gap_px) * 3;
  }
  return out;
}

}  // namespace ctfit
