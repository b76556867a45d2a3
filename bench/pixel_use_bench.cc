// What the fit's record of its pixels (FitResult::pixel_use,
// fit/pixel_use.h) costs beside the selection it records, on spheres of
// growing size; and a whole fit of the smallest for scale. Minimum of 3 runs
// each; the ratio column is the record's time over the selection's.
//
// Usage: pixel_use_bench
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <functional>

#include "../tests/support/test_scenes.h"
#include "ctfit/fit/fit_material.h"
#include "ctfit/fit/pixel_use.h"

namespace {
using Clock = std::chrono::steady_clock;

double MinSeconds(const std::function<void()>& f) {
  double best = 1e30;
  for (int k = 0; k < 3; ++k) {
    const Clock::time_point t0 = Clock::now();
    f();
    best = std::min(best, std::chrono::duration<double>(Clock::now() - t0).count());
  }
  return best;
}
}  // namespace

int main() {
  using namespace ctfit;
  const Material plastic = testing::MakeMaterial(0.2, 1.5, 0.3, {0.5, 0.3, 0.2});
  std::printf("%-8s %10s %12s %12s %8s\n", "size_px", "pixels", "select_s", "record_s", "ratio");
  for (int size : {256, 1024, 3000}) {
    RenderOptions o = testing::CentreSampledScene({0.3, 0.4, 1.0}, size);
    const Observation obs = testing::RenderObservation(plastic, o);
    const PixelSelection selection;
    PixelSamples samples;
    const double select = MinSeconds([&] { samples = SelectPixels(obs, 0, selection); });
    PixelUseMap use;
    const double record = MinSeconds([&] { use = RecordPixelUse(obs, selection, samples, 1); });
    std::printf(
        "%-8d %10zu %12.4f %12.4f %8.2f\n", size, samples.size(), select, record, record / select);
    if (size == 256) {
      const double fit = MinSeconds([&] { FitMaterial({obs}, {}); });
      std::printf("  (a whole fit of the %d px sphere: %.3f s)\n", size, fit);
    }
  }
}
