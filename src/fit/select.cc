// The fit's first stage: which pixels it sees, whether they carry a signal,
// and the footprint tolerance their noise allows (fit_state.h).
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "ctfit/fit/large_selection.h"
#include "fit_state.h"
#include "signal_check.h"

namespace ctfit::fit_internal {
namespace {

// The footprint tolerance where noise hides what a finer one would fix: the
// base tolerance serves near-noiseless pictures (renders), and a hundredth of
// the noise, up to 1e-4 of the value, noisy ones (photos), whose fits it makes
// cheaper (fewer pixels integrated). Throws NoSignalError for a selection
// with nothing to fit.
void CheckSignal(FitState* st) {
  const SignalLevel signal = MeasureSignal(st->samples);
  st->signal_level = signal.level;
  constexpr double kNoisyTolerance = 1e-4;
  if (signal.level > 0) {
    st->selection.footprint_tolerance =
        std::max(st->selection.footprint_tolerance,
                 std::min(kNoisyTolerance, 0.01 * signal.noise / signal.level));
  }
  if (!signal.HasSignal()) {
    std::ostringstream s;
    s << "no signal on the sphere: nothing to fit (its pixels span " << signal.spread
      << " in luminance, noise " << signal.noise << "; black, constant or all clipped?)";
    throw NoSignalError(s.str());
  }
}

}  // namespace

void SelectSamples(FitState* st) {
  // Beyond about a million pixels, smooth regions are area-averaged in k x k
  // blocks (the highlight stays at full resolution), so the solve's cost
  // stops growing with the image; and such inputs are never held pixel by
  // pixel (large_selection.h): the start comes from a grid of the pixels
  // and the brightest ones, the solve from one pass that aggregates.
  const PixelSelection& options = st->options.selection;
  const size_t aggregate_above = options.max_full_resolution_pixels;
  for (const Observation& o : st->observations) st->candidates += CountCandidatePixels(o, options);
  st->large = aggregate_above > 0 && st->candidates > aggregate_above;
  // The start's grid: ample for the scan's 40k and the polish's 8k pixels.
  constexpr double kSubsetPixels = 250000;
  const double candidates = double(st->candidates);
  st->subset_stride = st->large ? std::max(1, int(std::sqrt(candidates / kSubsetPixels))) : 1;
  st->subset_bright = std::min(0.01, 20000.0 / std::max(1.0, candidates));
  ReselectSamples(st);
  st->Lap(&st->result.timing.select);
  if (st->total == 0) {
    throw NoSignalError(
        "no signal on the sphere: nothing to fit (no usable pixel inside it: all saturated, "
        "outside the image or non-finite)");
  }
  st->selection = options;
  CheckSignal(st);
  if (st->total < kNumMaterialParameters) {
    throw std::invalid_argument("only " + std::to_string(st->total) +
                                " usable pixels inside the sphere (saturated, outside the "
                                "image or non-finite); check the circle and the exposure");
  }
  st->result.pixels = st->total;
  st->parameterization = Parameterization(st->samples.front().v_dot_h,
                                          !st->fixed[kParamEta],
                                          st->ks_free,
                                          st->colored,
                                          st->options.model);
}

void ReselectSamples(FitState* st) {
  st->samples.clear();
  st->total = 0;
  const std::vector<Observation> lit = st->ObservationsAtLights();
  for (size_t k = 0; k < lit.size(); ++k) {
    const PixelSelection& selection = st->options.selection;
    st->samples.push_back(
        st->large
            ? SelectPixelSubset(lit[k], int(k), selection, st->subset_stride, st->subset_bright)
            : SelectPixels(lit[k], int(k), selection));
    st->total += st->samples.back().size();
  }
}

}  // namespace ctfit::fit_internal
