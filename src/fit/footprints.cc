// The fit's samples at full resolution (fit_state.h): a large selection
// aggregated in blocks around the start's highlight, and each pixel that the
// start material varies across predicted as its footprint's mean.
#include <algorithm>
#include <cmath>

#include "ctfit/fit/large_selection.h"
#include "fit_state.h"

namespace ctfit::fit_internal {

void AddFootprints(FitState* st) {
  // Decided at the start material: after the scan, so the highlight's width
  // is known.
  const Material start_material = Material::FromVector(
      st->starts[st->best_start], st->options.fresnel_angle, st->colored, st->options.model);
  const std::vector<Observation> lit = st->ObservationsAtLights();  // moved by the polish if fitted
  FitResult& result = st->result;
  if (st->large) {
    st->start_scan.reset();  // the samples are replaced by the aggregated ones
    const double aggregate_above = double(st->options.selection.max_full_resolution_pixels);
    const int k = int(std::ceil(std::sqrt(double(st->candidates) / aggregate_above) * 1.5));
    result.pixels = 0;
    for (size_t o = 0; o < st->samples.size(); ++o) {
      AggregatedSelection a = SelectAggregatedPixels(
          lit[o], int(o), st->selection, start_material, k, st->selection.footprint_tolerance);
      st->samples[o] = std::move(a.samples);
      result.pixels += a.pixels;
      result.saturated_pixels += a.saturated_pixels;
      result.aggregated_blocks += a.aggregated_blocks;
    }
    result.aggregation = k;
  } else {
    for (const PixelSamples& s : st->samples) {
      result.saturated_pixels +=
          size_t(std::count(s.censored.begin(), s.censored.end(), uint8_t(1)));
    }
  }
  st->sample_count = 0;
  for (const PixelSamples& s : st->samples) st->sample_count += s.size();
  result.samples = st->sample_count;
  for (size_t k = 0; k < st->samples.size(); ++k) {
    result.footprint_pixels += AddPixelFootprints(
        lit[k], start_material, st->selection, &st->samples[k], !st->options.fit_light);
  }
  st->Lap(&result.timing.footprints);
}

}  // namespace ctfit::fit_internal
