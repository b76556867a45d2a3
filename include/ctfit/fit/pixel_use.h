#pragma once
// Which pixels of one picture entered a fit, and why the others around the
// sphere did not: the record the fit keeps of its own final selection, so
// that a report shows what was fitted instead of a selection made again.

#include <cstdint>
#include <vector>

#include "ctfit/fit/observation.h"
#include "ctfit/fit/pixel_samples.h"

namespace ctfit {

// What happened to one pixel near the sphere.
enum class PixelUse : uint8_t {
  kBackground = 0,  // outside the circle
  kUsed,            // a sample of the fit (alone or in an averaged block)
  kCensored,        // used as a lower bound: the pixel was saturated
  kSaturated,       // saturated and left out (censoring off)
  kMasked,          // zero in the user's mask
  kNonFinite,       // NaN or infinite in the file
  kRim,             // inside the circle, but outside the selection's disc
  kUnsampled,       // would be selected, but no sample of the fit holds it
};
constexpr int kNumPixelUses = 8;
const char* PixelUseName(PixelUse use);

// One picture's record over the circle's bounding box (clipped to the image).
struct PixelUseMap {
  int col0 = 0, row0 = 0, width = 0, height = 0;
  std::vector<uint8_t> use;  // PixelUse per pixel, row-major over the box

  // kBackground outside the box.
  PixelUse At(int col, int row) const;
  size_t Count(PixelUse u) const;
};

// The record of `samples`, the fit's final samples of `observation`: a
// sample with weight w > 1 stands for the aggregated `block` x `block`
// square at its (col, row). Pixels no sample covers get the reason the
// selection passed them over (rim, mask, saturation, non-finite).
PixelUseMap RecordPixelUse(const Observation& observation,
                           const PixelSelection& selection,
                           const PixelSamples& samples,
                           int block);

}  // namespace ctfit
