#pragma once
// The pixels of one observation a fit uses, with everything that depends only
// on the pixel computed once (normals, cosines, validity), structure of arrays.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "ctfit/fit/observation.h"
#include "ctfit/material/material.h"

namespace ctfit {

// What a pixel's value measures.
// kArea: the mean of the light over the pixel's square, as a camera's sensor
//   (and a supersampled render) records it.
// kPoint: the light at the pixel's centre (col + 0.5, row + 0.5), as a render
//   with one sample per pixel records it.
enum class PixelFootprint { kArea, kPoint };

// "area" or "point".
const char* PixelFootprintName(PixelFootprint footprint);
// Throws std::invalid_argument unless name is "area" or "point".
PixelFootprint ParsePixelFootprint(const std::string& name);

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
  // What the pixels measure. With kArea, where the shading curves within a
  // pixel (a sharp highlight, the rim of a small sphere, the terminator's
  // kink) the value at its centre is not its mean, and fitting centre
  // samples biases the result (ks and eta, for a sharp highlight on a small
  // sphere; tests/fit/footprint_test.cc). Such pixels are predicted as the mean of k x k
  // sub-samples at (col + (i + 0.5)/k, row + (j + 0.5)/k). With kPoint every pixel is predicted by
  // its centre sample.
  PixelFootprint footprint = PixelFootprint::kArea;
  // An area pixel's prediction is meant to be within footprint_tolerance of
  // its value. A pixel is integrated when, at the starting material, the
  // mean of its footprint_samples^2 sub-samples (the base k) and its centre
  // value differ by more than that, and always where the terminator crosses
  // it; its k then grows from the base with the shading's curvature across
  // it until the mean is within the tolerance, up to footprint_max_samples
  // (AddPixelFootprints). footprint_samples 1 turns integration off. The
  // tolerance is small because the centre errors it leaves share one sign
  // over many pixels (nz is concave), and ks and eta trade nearly one for
  // one: centre errors up to 1e-4 of the value moved ks by 2e-3.
  int footprint_samples = 4;
  int footprint_max_samples = 16;
  double footprint_tolerance = 2e-5;
  // Above this many pixels, smooth regions are averaged in blocks
  // (large_selection.h) so that fit time stays bounded; 0 never.
  size_t max_full_resolution_pixels = 1'000'000;
};

struct PixelSamples {
  int observation = 0;             // index into the fit's observation list
  std::vector<int> col, row;       // pixel indices
  std::vector<double> nx, ny, nz;  // unit normal (n.v = nz)
  std::vector<double> n_dot_l, n_dot_h;
  double v_dot_h = 1.0;  // the same for every pixel: orthographic view, one light
  // 3 per pixel: linear RGB divided by the light's intensity.
  std::vector<double> value;
  // 1 where the pixel was saturated: its values are lower bounds.
  std::vector<uint8_t> censored;
  // Pixel footprints (see PixelSelection::footprint): pixel i's k x k
  // sub-samples, k chosen per pixel, are [footprint_begin[i],
  // footprint_begin[i + 1]) of the sub-sample arrays; empty footprint_begin,
  // or an empty range, means the centre sample stands for the pixel.
  std::vector<uint32_t> footprint_begin;
  std::vector<double> sub_n_dot_l, sub_n_dot_h, sub_nx, sub_ny, sub_nz;
  // Aggregated samples (large_selection.h): how many camera pixels each
  // sample stands for; empty means one each. A sample's residual is scaled by
  // sqrt(weight), so its squared residual counts like its pixels' sum.
  std::vector<float> weight;
  // Aggregated samples: the length of their members' mean normal (just
  // below 1; the stored normal is its direction), so that a fitted light's
  // diffuse cosine, n.l times it, is the members' mean n.l exactly (n.l is
  // linear in n). Empty means 1 each.
  std::vector<float> mean_normal_length;

  double Weight(size_t i) const { return weight.empty() ? 1.0 : double(weight[i]); }
  // Camera pixels the samples stand for.
  double Represented() const {
    if (weight.empty()) return double(size());
    double sum = 0;
    for (float w : weight) sum += w;
    return sum;
  }

  bool HasFootprint(size_t i) const {
    return !footprint_begin.empty() && footprint_begin[i + 1] > footprint_begin[i];
  }

  size_t size() const { return col.size(); }
};

// Adds footprint sub-samples to the pixels whose centre value misrepresents
// their mean at `material` (PixelSelection::footprint_tolerance), as many per
// pixel as its mean needs to be within footprint_tolerance; returns how many
// pixels were given one (none with PixelFootprint::kPoint). A cheap bound on
// the shading's curvature skips the test where a pixel is small next to the
// highlight's width and the rim, and so does, far from the highlight, a
// ceiling on the specular term over the pixel (Cook-Torrance's one lobe),
// which bounds how far it can move the pixel's mean. With `light_is_fixed`
// (the fit holds the observation's light) a terminator pixel's k is the
// fewest whose computed error of the diffuse kink, with the smooth terms'
// bounds, is within the tolerance, not the bound's.
size_t AddPixelFootprints(const Observation& observation,
                          const Material& material,
                          const PixelSelection& selection,
                          PixelSamples* samples,
                          bool light_is_fixed = false);

// Replaces each aligned k x k block of `samples` that the block rule takes
// (src/fit/block_aggregation.h: smooth shading at `material`, every pixel
// selected and unsaturated) by one sample; returns how many blocks it took.
// Call before AddPixelFootprints. Fits use SelectAggregatedPixels
// (large_selection.h), which applies the same rule without first holding
// every pixel; this two-pass form is the tests' reference for its traversal.
size_t AggregateSmoothPixels(const Observation& observation,
                             const Material& material,
                             int k,
                             double tolerance,
                             PixelSamples* samples);

// At most about `target` pixels of `samples`: every k-th pixel, plus every
// pixel in the brightest percent (at most target/2 of them) so a small
// highlight is never thinned away.
// Returns the input unchanged if it is small enough. With `kept`, (*kept)[k]
// lists the indices into samples[k] of the pixels kept in the k-th output.
std::vector<PixelSamples> Subsample(const std::vector<PixelSamples>& samples,
                                    size_t target,
                                    std::vector<std::vector<uint32_t>>* kept = nullptr);

// Pixels inside the selection that are finite and not saturated.
PixelSamples SelectPixels(const Observation& observation,
                          int observation_index,
                          const PixelSelection& selection);

}  // namespace ctfit
