// Whether a selection carries a signal: its spread, noise from second
// differences and median level (signal_check.h).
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
      // Samples are in row order: the next two are the right-hand
      // neighbours when they sit one and two columns on in the same row (one
      // camera pixel each). Their second difference cancels the shading's
      // gradient, which first differences would count as noise.
      auto single = [&](size_t j) { return s.weight.empty() || s.weight[j] == 1.0f; };
      if (i + 2 < s.size() && single(i) && single(i + 1) && single(i + 2) && !s.censored[i + 1] &&
          !s.censored[i + 2] && s.row[i + 2] == s.row[i] && s.col[i + 1] == s.col[i] + 1 &&
          s.col[i + 2] == s.col[i] + 2) {
        const double y1 =
            Rec709Luminance(s.value[3 * i + 3], s.value[3 * i + 4], s.value[3 * i + 5]);
        const double y2 =
            Rec709Luminance(s.value[3 * i + 6], s.value[3 * i + 7], s.value[3 * i + 8]);
        differences.push_back(std::abs(y - 2 * y1 + y2));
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
  // Median |y0 - 2 y1 + y2| of independent noise: 0.6745 sqrt(6) sigma.
  // Curvature of the shading adds a little (a highlight's), erring toward
  // more noise.
  if (!differences.empty()) level.noise = quantile(differences, 0.5) / (0.6745 * std::sqrt(6.0));
  return level;
}

}  // namespace ctfit::fit_internal
