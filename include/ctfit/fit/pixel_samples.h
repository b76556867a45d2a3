#pragma once
// The pixels of one observation a fit uses, with everything that depends only
// on the pixel computed once (normals, cosines, validity), structure of arrays.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "ctfit/fit/observation.h"

namespace ctfit {

struct PixelSelection {
  // Use pixels whose centre lies within this fraction of the radius (the rim
  // is where circle errors tilt normals most and the silhouette mixes in
  // background) and whose whole square lies inside the circle.
  double rim_fraction = 0.98;
  // Keep saturated pixels as censored observations: the true value is at
  // least what the sensor clipped at, so the fit is told "not darker than
  // this" instead of nothing. Without them a fit may put an arbitrarily tall,
  // narrow peak inside a clipped highlight (seen on DiLiGenT: ks 26, m 0.03).
  bool censor_saturated = true;
};

struct PixelSamples {
  int observation = 0;          // index into the fit's observation list
  std::vector<int> col, row;    // pixel indices
  std::vector<double> nx, ny, nz;  // unit normal (n.v = nz)
  std::vector<double> n_dot_l, n_dot_h;
  double v_dot_h = 1.0;         // the same for every pixel: orthographic view, one light
  // 3 per pixel: linear RGB divided by the light's intensity.
  std::vector<double> value;
  // 1 where the pixel was saturated: its values are lower bounds.
  std::vector<uint8_t> censored;

  size_t size() const { return col.size(); }
};

// At most about `target` pixels of `samples`: every k-th pixel, plus every
// pixel in the brightest percent so a small highlight is never thinned away.
// Returns the input unchanged if it is small enough.
std::vector<PixelSamples> Subsample(const std::vector<PixelSamples>& samples, size_t target);

// Pixels inside the selection that are finite and not saturated.
PixelSamples SelectPixels(const Observation& observation,
                          int observation_index,
                          const PixelSelection& selection);

}  // namespace ctfit
