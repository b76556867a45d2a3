// The fit's record of the pixels it used (pixel_use.h).
#include "ctfit/fit/pixel_use.h"

#include <algorithm>
#include <cmath>

#include "ctfit/geometry/sphere.h"
#include "ctfit/util/enum_names.h"
#include "selection_disc.h"

namespace ctfit {

const char* PixelUseName(PixelUse use) {
  static constexpr EnumName<PixelUse> kNames[] = {{PixelUse::kBackground, "background"},
                                                  {PixelUse::kUsed, "used"},
                                                  {PixelUse::kCensored, "used as lower bound"},
                                                  {PixelUse::kSaturated, "saturated, left out"},
                                                  {PixelUse::kMasked, "outside the mask"},
                                                  {PixelUse::kNonFinite, "not finite"},
                                                  {PixelUse::kRim, "rim, left out"},
                                                  {PixelUse::kUnsampled, "in no sample"}};
  return NameOf(use, kNames, "unknown");
}

PixelUse PixelUseMap::At(int col, int row) const {
  const int x = col - col0, y = row - row0;
  if (x < 0 || y < 0 || x >= width || y >= height) return PixelUse::kBackground;
  return PixelUse(use[size_t(y) * width + x]);
}

size_t PixelUseMap::Count(PixelUse u) const {
  return size_t(std::count(use.begin(), use.end(), uint8_t(u)));
}

namespace {

// Why the selection passed over a pixel inside the circle, in the order its
// tests run (selection_disc.h): the disc first, so a masked rim pixel is rim.
PixelUse Reason(const Observation& o, const fit_internal::SelectionDisc& disc, int col, int row) {
  const Image& img = *o.image;
  if (disc.empty() || !disc.InDisc(col, row)) return PixelUse::kRim;
  if (o.mask && !(*o.mask)[img.PixelIndex(col, row)]) return PixelUse::kMasked;
  if (img.IsSaturated(col, row)) return PixelUse::kSaturated;
  const float* v = img.At(col, row);
  if (!std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2]))
    return PixelUse::kNonFinite;
  return PixelUse::kUnsampled;
}

}  // namespace

PixelUseMap RecordPixelUse(const Observation& observation,
                           const PixelSelection& selection,
                           const PixelSamples& samples,
                           int block) {
  const Image& img = *observation.image;
  const Circle& c = observation.sphere;
  PixelUseMap map;
  map.col0 = std::max(0, int(std::floor(c.cx_px - c.radius_px)));
  map.row0 = std::max(0, int(std::floor(c.cy_px - c.radius_px)));
  const int col1 = std::min(img.width - 1, int(std::ceil(c.cx_px + c.radius_px)));
  const int row1 = std::min(img.height - 1, int(std::ceil(c.cy_px + c.radius_px)));
  map.width = std::max(0, col1 - map.col0 + 1);
  map.height = std::max(0, row1 - map.row0 + 1);
  map.use.assign(size_t(map.width) * map.height, uint8_t(PixelUse::kBackground));
  auto mark = [&](int col, int row, PixelUse u) {
    const int x = col - map.col0, y = row - map.row0;
    if (x >= 0 && y >= 0 && x < map.width && y < map.height)
      map.use[size_t(y) * map.width + x] = uint8_t(u);
  };
  for (size_t i = 0; i < samples.size(); ++i) {
    const PixelUse u = samples.censored[i] ? PixelUse::kCensored : PixelUse::kUsed;
    const int k = samples.Weight(i) > 1.0 ? std::max(1, block) : 1;
    for (int dy = 0; dy < k; ++dy)
      for (int dx = 0; dx < k; ++dx) mark(samples.col[i] + dx, samples.row[i] + dy, u);
  }
  const fit_internal::SelectionDisc disc(observation, selection);
  for (int row = map.row0; row <= row1; ++row) {
    for (int col = map.col0; col <= col1; ++col) {
      if (map.At(col, row) != PixelUse::kBackground) continue;
      if (!PixelInsideCircle(c, col, row) && !(NormalizedRadius(c, col + 0.5, row + 0.5) < 1.0))
        continue;
      mark(col, row, Reason(observation, disc, col, row));
    }
  }
  return map;
}

}  // namespace ctfit
