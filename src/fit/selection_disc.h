#pragma once
// Which pixels a selection takes (PixelSelection), written once for
// SelectPixels and the large-input passes (large_selection.h): a pixel is
// used if its centre lies within rim_fraction r of the circle's centre and
// its whole square inside the circle (centre distance + half diagonal < r),
// together: centre distance < limit; and it is inside the mask, finite, and
// unsaturated unless saturated pixels are censored.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "ctfit/fit/observation.h"
#include "ctfit/fit/pixel_samples.h"
#include "ctfit/geometry/sphere.h"

namespace ctfit::fit_internal {

class SelectionDisc {
 public:
  SelectionDisc(const Observation& observation, const PixelSelection& selection)
      : o_(observation),
        image_(*observation.image),
        circle_(observation.sphere),
        censor_saturated_(selection.censor_saturated),
        limit_(std::min(selection.rim_fraction * circle_.radius_px,
                        circle_.radius_px - kHalfPixelDiagonal)),
        inverse_radius_(1.0 / circle_.radius_px) {
    const double reach = std::max(0.0, limit_);
    row0_ = std::max(0, int(std::floor(circle_.cy_px - reach)));
    row1_ = std::min(image_.height - 1, int(std::ceil(circle_.cy_px + reach)));
    col0_ = std::max(0, int(std::floor(circle_.cx_px - reach)));
    col1_ = std::min(image_.width - 1, int(std::ceil(circle_.cx_px + reach)));
  }

  bool empty() const { return !(limit_ > 0) || row0_ > row1_ || col0_ > col1_; }
  int row0() const { return row0_; }
  int row1() const { return row1_; }
  int col0() const { return col0_; }
  int col1() const { return col1_; }

  // The columns [first, last] of `row` whose centres may lie inside; false
  // if none. Visiting only these keeps a pass proportional to the disc.
  bool Columns(int row, int* first, int* last) const {
    const double dy = row + 0.5 - circle_.cy_px;
    const double half_width2 = limit_ * limit_ - dy * dy;
    if (half_width2 <= 0) return false;
    const double half_width = std::sqrt(half_width2);
    *first = std::max(col0_, int(std::floor(circle_.cx_px - half_width - 0.5)));
    *last = std::min(col1_, int(std::ceil(circle_.cx_px + half_width - 0.5)));
    return *first <= *last;
  }

  struct Pixel {
    double nx, ny, nz;  // the unit normal at the pixel's centre
    const float* rgb;   // as decoded (not yet divided by the light's intensity)
    bool saturated;
  };

  // Whether the pixel's centre lies within the disc (rim_fraction, and the
  // whole square inside the circle); the other tests come after.
  bool InDisc(int col, int row) const {
    const double dx = col + 0.5 - circle_.cx_px, dy = row + 0.5 - circle_.cy_px;
    return dx * dx + dy * dy < limit_ * limit_;
  }

  // The pixel, if the selection takes it.
  bool Take(int col, int row, Pixel* p) const {
    if (!InDisc(col, row)) return false;
    const double dx = col + 0.5 - circle_.cx_px, dy = row + 0.5 - circle_.cy_px;
    if (col < 0 || row < 0 || col >= image_.width || row >= image_.height) return false;
    if (o_.mask && !(*o_.mask)[image_.PixelIndex(col, row)]) return false;
    p->saturated = image_.IsSaturated(col, row);
    if (p->saturated && !censor_saturated_) return false;
    p->rgb = image_.At(col, row);
    if (!std::isfinite(p->rgb[0]) || !std::isfinite(p->rgb[1]) || !std::isfinite(p->rgb[2]))
      return false;
    // SphereNormalAt, inline (geometry/sphere.h): n = (dx, -dy, nz) / r.
    p->nx = dx * inverse_radius_;
    p->ny = -dy * inverse_radius_;
    p->nz = std::sqrt(std::max(0.0, 1.0 - p->nx * p->nx - p->ny * p->ny));
    return true;
  }

 private:
  const Observation& o_;
  const Image& image_;
  const Circle& circle_;
  bool censor_saturated_;
  double limit_, inverse_radius_;
  int row0_ = 0, row1_ = -1, col0_ = 0, col1_ = -1;
};

// Appends one sample (a pixel, or an aggregated block with weight > 1).
inline void PushSample(PixelSamples* s,
                       int col,
                       int row,
                       const Eigen::Vector3d& n,
                       double n_dot_l,
                       const Eigen::Vector3d& h,
                       const double* value,
                       bool censored) {
  s->col.push_back(col);
  s->row.push_back(row);
  s->nx.push_back(n.x());
  s->ny.push_back(n.y());
  s->nz.push_back(n.z());
  s->n_dot_l.push_back(n_dot_l);
  s->n_dot_h.push_back(n.dot(h));
  for (int c = 0; c < 3; ++c) s->value.push_back(value[c]);
  s->censored.push_back(censored ? 1 : 0);
}

}  // namespace ctfit::fit_internal
