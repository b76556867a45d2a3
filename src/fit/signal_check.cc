#include "signal_check.h"

#include <algorithm>
#include <cmath>

#include "ctfit/image/color.h"

namespace ctfit::fit_internal {

SignalLevel MeasureSignal(const std::vector<PixelSamples>& samples) {
  std::vector<double> values, differences;
  for (const PixelSamples& s : samples) {
    for (size_t i = 0; i < s.size(); ++i) {
      if (s.censored[i]) continue;
      const double y = Rec709Luminance(s.value[3 * i], s.value[3 * i + 1], s.value[3 * i + 2]);
      values.push_back(y);
      // Samples are in row order: the next one is the right-hand neighbour
      // when it sits one column on in the same row (one camera pixel each).
      const bool single = s.weight.empty() || s.weight[i] == 1.0f;
      if (i + 1 < s.size() && single && !s.censored[i + 1] && s.row[i + 1] == s.row[i] &&
          s.col[i + 1] == s.col[i] + 1 && (s.weight.empty() || s.weight[i + 1] == 1.0f)) {
        differences.push_back(std::abs(
            Rec709Luminance(s.value[3 * i + 3], s.value[3 * i + 4], s.value[3 * i + 5]) - y));
      }
    }
  }
  SignalLevel level;
  if (values.empty()) return level;
  auto quantile = [](std::vector<double>& v, double q) {
    const size_t k = size_t(q * double(v.size() - 1));
    std::nth_element(v.begin(), v.begin() + k, v.end());
    return v[k];
  };
  level.level = quantile(values, 0.5);
  const double hi = quantile(values, 0.99), lo = quantile(values, 0.01);
  level.spread = hi - lo;
  // Median |difference| of two pixels' independent noise: 0.6745 sqrt(2) sigma.
  // Shading adds to it, so this errs toward more noise, which only makes the
  // test stricter for spheres whose shading is itself barely a few sigmas.
  if (!differences.empty()) level.noise = quantile(differences, 0.5) / (0.6745 * std::sqrt(2.0));
  return level;
}

}  // namespace ctfit::fit_internal
