#include "ctfit/fit/large_selection.h"

#include <algorithm>
#include <cmath>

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
  const double ks = material.ks.maxCoeff();
  auto specular_at = [&](const Eigen::Vector3d& n) {
    const ShadingCosines<double> c = ComputeShadingCosines<double>(n, light.l, kViewDirection);
    return ks * CookTorranceS(c, material.m, material.eta, material.fresnel_angle);
  };
  // Where tan^2 of every member's angle to h exceeds 50 m^2, D is below
  // e^-50 / (m^2 cos^4) there and the specular test below cannot fail (a
  // difference of 1e-17 against a tolerance of 1e-7): skip its exp()s.
  const double far_tan2 = 50.0 * material.m * material.m;

  struct Member {
    int col, row;
    SelectionDisc::Pixel p;
  };
  std::vector<Member> members;
  members.reserve(size_t(k) * k);
  const int by0 = disc.row0() - disc.row0() % k, bx0 = disc.col0() - disc.col0() % k;
  for (int by = by0; by <= disc.row1(); by += k) {
    for (int bx = bx0; bx <= disc.col1(); bx += k) {
      members.clear();
      bool whole = true;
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
      for (const Member& m : members) result.saturated_pixels += m.p.saturated;
      // The rules of AggregateSmoothPixels (pixel_samples.h): every pixel of
      // the block selected and unsaturated, all on one side of the
      // terminator, and the specular term at the mean normal within
      // `tolerance` of its mean.
      bool aggregate = whole && k > 1;
      Eigen::Vector3d n_sum = Eigen::Vector3d::Zero();
      double n_dot_l = 0.0, value[3] = {0, 0, 0};
      if (aggregate) {
        bool lit = false, dark = false;
        double min_tan2 = std::numeric_limits<double>::infinity();
        for (const Member& m : members) {
          const Eigen::Vector3d n(m.p.nx, m.p.ny, m.p.nz);
          const double nl = n.dot(light.l), nh = n.dot(light.h);
          n_sum += n;
          n_dot_l += nl;
          (nl > 1e-3 ? lit : dark) = true;
          min_tan2 = std::min(min_tan2, nh > 0 ? (1.0 - nh * nh) / (nh * nh) : std::numeric_limits<double>::infinity());
          double v[3];
          DivideByIntensity(observation, m.p.rgb, v);
          for (int c = 0; c < 3; ++c) value[c] += v[c];
        }
        const double count = double(members.size());
        aggregate = !(lit && dark);
        if (aggregate && !(min_tan2 > far_tan2)) {
          double specular = 0.0;
          for (const Member& m : members) specular += specular_at(Eigen::Vector3d(m.p.nx, m.p.ny, m.p.nz));
          const double brightness = (value[0] + value[1] + value[2]) / (3.0 * count);
          aggregate = std::abs(specular_at(n_sum.normalized()) - specular / count) <= tolerance * std::max(brightness, 1e-3);
        }
        if (aggregate) {
          for (double& v : value) v /= count;
          PushSample(&out, bx, by, n_sum.normalized(), n_dot_l / count, light.h, value, false);
          out.weight.push_back(float(count));
          out.mean_normal_length.push_back(float(n_sum.norm() / count));
          ++result.aggregated_blocks;
          continue;
        }
      }
      for (const Member& m : members) {
        double v[3];
        DivideByIntensity(observation, m.p.rgb, v);
        const Eigen::Vector3d n(m.p.nx, m.p.ny, m.p.nz);
        PushSample(&out, m.col, m.row, n, n.dot(light.l), light.h, v, m.p.saturated);
        out.weight.push_back(1.0f);
        out.mean_normal_length.push_back(1.0f);
      }
    }
  }
  return result;
}

}  // namespace ctfit
