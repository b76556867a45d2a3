#pragma once
// Is there anything on the sphere to fit? A black, all-clipped or constant
// sphere has no shading to explain, and a fit to it would print parameters
// that nothing determined.

#include <vector>

#include "ctfit/fit/pixel_samples.h"

namespace ctfit::fit_internal {

struct SignalLevel {
  double spread = 0.0;  // luminance, 99th minus 1st percentile over the samples
  double noise =
      0.0;  // per-pixel noise sigma from horizontal neighbours' second differences (robust)
  double level = 0.0;  // median luminance
  // A signal is a spread of several noise sigmas, and more than round-off.
  bool HasSignal() const { return spread > 6.0 * noise && spread > 1e-9; }
};

// Over the unsaturated samples (censored ones are lower bounds, not values).
SignalLevel MeasureSignal(const std::vector<PixelSamples>& samples);

}  // namespace ctfit::fit_internal
