#pragma once
// Pixel selection for large inputs without holding every pixel.
//
// A 24 MP photo's sphere covers about 7M pixels. SelectPixels stores ten
// arrays per pixel for them (520 MB; most of a second, much of it the kernel
// zeroing fresh pages), only for the grid scan to read 40k of them and
// AggregateSmoothPixels to fold the rest into 16-pixel blocks. These two
// functions do the same work in passes over the image that store only what
// is used:
//   - SelectPixelSubset, before the start material is known: a regular
//     grid of the selection, plus its brightest pixels at full resolution
//     (the scan's and polish's subsamples are drawn from it);
//   - SelectAggregatedPixels, once it is known: the samples SelectPixels
//     followed by AggregateSmoothPixels gives (up to their order), in one
//     pass over k x k blocks.

#include <cstddef>

#include "ctfit/fit/pixel_samples.h"

namespace ctfit {

// Pixels the selection's disc could contain, clipped to the image (before
// masks, saturation and non-finite values): decides whether an input is
// large, in O(rows).
size_t CountCandidatePixels(const Observation& observation, const PixelSelection& selection);

// Every selected pixel on every stride-th row and column, and every selected
// pixel at least as bright (sum of channels) as the brightest `bright`
// fraction of those grid pixels.
PixelSamples SelectPixelSubset(const Observation& observation,
                               int observation_index,
                               const PixelSelection& selection,
                               int stride,
                               double bright);

struct AggregatedSelection {
  PixelSamples samples;
  size_t pixels = 0;            // camera pixels the samples stand for
  size_t saturated_pixels = 0;  // of them, saturated (censored) ones
  size_t aggregated_blocks = 0;
};

// = SelectPixels, then AggregateSmoothPixels(material, k, tolerance).
AggregatedSelection SelectAggregatedPixels(const Observation& observation,
                                           int observation_index,
                                           const PixelSelection& selection,
                                           const Material& material,
                                           int k,
                                           double tolerance);

}  // namespace ctfit
