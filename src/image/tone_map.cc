// Display copies of linear images (tone_map.h).
#include "ctfit/image/tone_map.h"

#include <algorithm>
#include <cmath>

#include "ctfit/image/color.h"

namespace ctfit {

double AutoExposureWhite(const Image& image) {
  std::vector<float> lum;
  const size_t count = size_t(image.width) * image.height;
  const size_t step = std::max<size_t>(1, count / 200000);
  for (size_t i = 0; i < count; i += step) {
    const float* p = &image.rgb[3 * i];
    const float y = Rec709Luminance(p);
    if (std::isfinite(y)) lum.push_back(y);
  }
  if (lum.empty()) return 1.0;
  const size_t k = size_t(0.995 * double(lum.size() - 1));
  std::nth_element(lum.begin(), lum.begin() + k, lum.end());
  return lum[k] > 1e-9 ? lum[k] : 1.0;
}

std::vector<uint8_t> ToneMapToSrgb8(const Image& image, double white) {
  std::vector<uint8_t> out(image.rgb.size());
  // A 4096-entry table of the sRGB encoding: one lookup per value instead of
  // a pow(), which matters for large photographs.
  constexpr int kTable = 4096;
  static const std::vector<uint8_t> table = [] {
    std::vector<uint8_t> t(kTable + 1);
    for (int i = 0; i <= kTable; ++i)
      t[i] = uint8_t(std::lround(255.0 * LinearToSrgb(double(i) / kTable)));
    return t;
  }();
  const double gain = kTable / white;
  for (size_t i = 0; i < image.rgb.size(); ++i) {
    const double v = std::isfinite(image.rgb[i]) ? image.rgb[i] * gain : 0.0;
    out[i] = table[size_t(std::clamp(v, 0.0, double(kTable)))];
  }
  return out;
}

}  // namespace ctfit
