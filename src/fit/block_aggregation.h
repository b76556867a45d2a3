#pragma once
// The rule that averages an aligned k x k block of pixels into one residual
// sample (large inputs; docs/conventions.md, "Which pixels a fit uses"), written once
// for SelectAggregatedPixels (large_selection.h) and AggregateSmoothPixels
// (pixel_samples.h).
//
// A block whose pixels are all selected and unsaturated becomes one sample
// when
//   - all of it lies on one side of the terminator (max(n.l, 0) is linear in
//     n only there, so the members' mean n.l is exact for the diffuse term),
//   - and, at the start material, the specular term at the members' mean
//     normal is within `tolerance` of the block's brightness of their mean
//     specular (as a pixel footprint's centre must stand for its mean,
//     AddPixelFootprints); the highlight so stays at full resolution.
// The sample carries the members' mean value and mean n.l, the direction of
// their mean normal and its length (for fitted lights, pixel_samples.h), and
// weight k^2.

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <optional>
#include <vector>

#include "ctfit/brdf/cook_torrance.h"
#include "ctfit/fit/pixel_samples.h"
#include "ctfit/material/material.h"
#include "selection_disc.h"

namespace ctfit::fit_internal {

struct BlockMember {
  Eigen::Vector3d n;  // unit normal at the pixel's centre
  double n_dot_l;
  double value[3];  // divided by the light's intensity
};

class BlockRule {
 public:
  // l, h: the light and half vector the block is judged under.
  BlockRule(const Material& material,
            const Eigen::Vector3d& l,
            const Eigen::Vector3d& h,
            double tolerance)
      : material_(material),
        slots_(material.ToVector()),
        l_(l),
        h_(h),
        tolerance_(tolerance),
        // Beckmann's tail only (the broader lobe's, with two); GGX's falls as
        // a power and is never skipped.
        far_tan2_(material.model == ModelKind::kCookTorrance ? 50.0 * material.m * material.m
                  : material.model == ModelKind::kCookTorrance2
                      ? 50.0 * std::max(material.m, material.m2) * std::max(material.m, material.m2)
                      : std::numeric_limits<double>::infinity()) {}

  // Appends the block's sample to `out` and returns true if the rule takes
  // it; `members`: all k^2 pixels of the block, each selected and unsaturated.
  bool Aggregate(const std::vector<BlockMember>& members,
                 int col,
                 int row,
                 PixelSamples* out) const {
    Eigen::Vector3d n_sum = Eigen::Vector3d::Zero();
    double n_dot_l = 0.0, value[3] = {0, 0, 0};
    bool lit = false, dark = false;
    double min_tan2 = std::numeric_limits<double>::infinity();
    for (const BlockMember& m : members) {
      n_sum += m.n;
      n_dot_l += m.n_dot_l;
      (m.n_dot_l > 1e-3 ? lit : dark) = true;
      const double nh = m.n.dot(h_);
      min_tan2 = std::min(
          min_tan2, nh > 0 ? (1.0 - nh * nh) / (nh * nh) : std::numeric_limits<double>::infinity());
      for (int c = 0; c < 3; ++c) value[c] += m.value[c];
    }
    if (members.size() < 2 || (lit && dark)) return false;
    const double count = double(members.size());
    // Where tan^2 of every member's angle to h exceeds 50 m^2, Beckmann's D
    // is below e^-50 / (m^2 cos^4) there and the specular test cannot fail
    // (a difference of 1e-17 against a tolerance of 1e-7): skip its exp()s.
    if (!(min_tan2 > far_tan2_)) {
      double specular = 0.0;
      for (const BlockMember& m : members) specular += SpecularAt(m.n);
      const double brightness = (value[0] + value[1] + value[2]) / (3.0 * count);
      if (std::abs(SpecularAt(n_sum.normalized()) - specular / count) >
          tolerance_ * std::max(brightness, 1e-3)) {
        return false;
      }
    }
    for (double& v : value) v /= count;
    PushSample(out, col, row, n_sum.normalized(), n_dot_l / count, h_, value, false);
    out->weight.push_back(float(count));
    out->mean_normal_length.push_back(float(n_sum.norm() / count));
    return true;
  }

 private:
  // The specular part at a unit normal (its largest channel: the strictest
  // test), whichever the model.
  double SpecularAt(const Eigen::Vector3d& n) const {
    const ShadingCosines<double> c = ComputeShadingCosines<double>(n, l_, kViewDirection);
    return MaterialTerms(material_, slots_, c).specular.maxCoeff();
  }

  const Material& material_;
  MaterialVector slots_;  // material_.ToVector(), once
  Eigen::Vector3d l_, h_;
  double tolerance_;
  double far_tan2_;
};

}  // namespace ctfit::fit_internal
