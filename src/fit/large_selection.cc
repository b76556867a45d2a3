// Pixel selection for images beyond a million pixels: a subset for the start,
// aggregated blocks for the solve (large_selection.h).
#include "ctfit/fit/large_selection.h"

#include <algorithm>
#include <cmath>

#include "block_aggregation.h"
#include "ctfit/brdf/cook_torrance.h"
#include "selection_disc.h"

namespace ctfit {
namespace {

using fit_internal::PushSample;
using fit_internal::SelectionDisc;

struct Start {
  Eigen::Vector3d l, h;
  double v_dot_h;
};

Start LightOf(const Observation& o) {
  Start s;
  s.l = NormalizedDirection(o.light, "light");
  s.h = (s.l + kViewDirection).normalized();
  s.v_dot_h = ComputeShadingCosines<double>(kViewDirection, s.l, kViewDirection).v_dot_h;
  return s;
}

PixelSamples EmptySamples(int observation_index, const Start& light) {
  PixelSamples s;
  s.observation = observation_index;
  s.v_dot_h = light.v_dot_h;
  return s;
}

void DivideByIntensity(const Observation& o, const float* rgb, double* value) {
  for (int c = 0; c < 3; ++c) value[c] = rgb[c] / o.intensity[c];
}

}  // namespace

size_t CountCandidatePixels(const Observation& observation, const PixelSelection& selection) {
  observation.Check();
  const SelectionDisc disc(observation, selection);
  if (disc.empty()) return 0;
  size_t count = 0;
  for (int row = disc.row0(); row <= disc.row1(); ++row) {
    int first, last;
    if (disc.Columns(row, &first, &last)) count += size_t(last - first + 1);
  }
  return count;
}

PixelSamples SelectPixelSubset(const Observation& observation,
                               int observation_index,
                               const PixelSelection& selection,
                               int stride,
                               double bright) {
  observation.Check();
  const Start light = LightOf(observation);
  PixelSamples out = EmptySamples(observation_index, light);
  const SelectionDisc disc(observation, selection);
  if (disc.empty()) return out;
  stride = std::max(1, stride);
  auto on_grid = [&](int col, int row) { return col % stride == 0 && row % stride == 0; };
  auto brightness = [](const float* rgb) { return double(rgb[0]) + rgb[1] + rgb[2]; };
  // The grid's brightness percentile, then the grid and the bright pixels.
  std::vector<double> grid;
  for (int row = disc.row0(); row <= disc.row1(); ++row) {
    int first, last;
    if (row % stride || !disc.Columns(row, &first, &last)) continue;
    for (int col = first; col <= last; ++col) {
      SelectionDisc::Pixel p;
      if (on_grid(col, row) && disc.Take(col, row, &p)) grid.push_back(brightness(p.rgb));
    }
  }
  double threshold = std::numeric_limits<double>::infinity();
  if (!grid.empty() && bright > 0) {
    const size_t q = size_t(std::clamp(1.0 - bright, 0.0, 1.0) * double(grid.size() - 1));
    std::nth_element(grid.begin(), grid.begin() + q, grid.end());
    threshold = grid[q];
  }
  for (int row = disc.row0(); row <= disc.row1(); ++row) {
    int first, last;
    if (!disc.Columns(row, &first, &last)) continue;
    for (int col = first; col <= last; ++col) {
      SelectionDisc::Pixel p;
      if (!disc.Take(col, row, &p)) continue;
      if (!on_grid(col, row) && !(brightness(p.rgb) >= threshold)) continue;
      double value[3];
      DivideByIntensity(observation, p.rgb, value);
      const Eigen::Vector3d n(p.nx, p.ny, p.nz);
      PushSample(&out, col, row, n, n.dot(light.l), light.h, value, p.saturated);
    }
  }
  return out;
}

AggregatedSelection SelectAggregatedPixels(const Observation& observation,
                                           int observation_index,
                                           const PixelSelection& selection,
                                           const Material& material,
                                           int k,
                                           double tolerance) {
  observation.Check();
  const Start light = LightOf(observation);
  AggregatedSelection result;
  result.samples = EmptySamples(observation_index, light);
  PixelSamples& out = result.samples;
  const SelectionDisc disc(observation, selection);
  if (disc.empty()) return result;
  k = std::max(1, k);
  const fit_internal::BlockRule rule(material, light.l, light.h, tolerance);
  struct Member {
    int col, row;
    SelectionDisc::Pixel p;
  };
  std::vector<Member> members;
  std::vector<fit_internal::BlockMember> block;
  members.reserve(size_t(k) * k);
  block.reserve(size_t(k) * k);
  const int by0 = disc.row0() - disc.row0() % k, bx0 = disc.col0() - disc.col0() % k;
  for (int by = by0; by <= disc.row1(); by += k) {
    for (int bx = bx0; bx <= disc.col1(); bx += k) {
      members.clear();
      bool whole = true;  // every pixel of the block selected and unsaturated
      for (int row = by; row < by + k; ++row) {
        for (int col = bx; col < bx + k; ++col) {
          Member m{col, row, {}};
          if (disc.Take(col, row, &m.p)) {
            members.push_back(m);
            whole = whole && !m.p.saturated;
          } else {
            whole = false;
          }
        }
      }
      if (members.empty()) continue;
      result.pixels += members.size();
      block.clear();
      for (const Member& m : members) {
        result.saturated_pixels += m.p.saturated;
        fit_internal::BlockMember b{Eigen::Vector3d(m.p.nx, m.p.ny, m.p.nz), 0.0, {}};
        b.n_dot_l = b.n.dot(light.l);
        DivideByIntensity(observation, m.p.rgb, b.value);
        block.push_back(b);
      }
      if (whole && rule.Aggregate(block, bx, by, &out)) {
        ++result.aggregated_blocks;
        continue;
      }
      for (size_t j = 0; j < members.size(); ++j) {
        PushSample(&out,
                   members[j].col,
                   members[j].row,
                   block[j].n,
                   block[j].n_dot_l,
                   light.h,
                   block[j].value,
                   members[j].p.saturated);
        out.weight.push_back(1.0f);
        out.mean_normal_length.push_back(1.0f);
      }
    }
  }
  return result;
}

}  // namespace ctfit
