#pragma once
// The median of a list, as the circle choices and summaries take it.

#include <algorithm>
#include <vector>

namespace ctfit {

// The middle value; of an even count, the upper of the two middle ones (a
// value of the list, not an average). 0 for an empty list.
inline double Median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
  return values[values.size() / 2];
}

}  // namespace ctfit
