#pragma once
// Sub-pixel position of a sphere's silhouette along one radial profile, by
// fitting a model of the profile rather than taking the derivative's peak.
//
// Why: near the rim the shading of a lit sphere varies like sqrt(distance to
// the rim) (n_z = sqrt(1 - rho^2) ~ sqrt(2 t / r)), so under frontal light on
// a dark background there is almost no step at the silhouette, only a kink,
// and the derivative's peak sits half a pixel or more inside it.
// The model, with x = t - e the distance past the edge e along the ray:
//   p(x) = K * [ a0 + a1 H(x) + a2 x H(x) + a3 sqrt(-x) H(-x) + a4 (-x) H(-x) ]
// (H the unit step, K a Gaussian blur of width sigma: the pixel footprint,
// the detector's own smoothing and interpolation). For a fixed e the model is
// linear in a0..a4, so e is found by scanning its squared error.

#include <vector>

namespace ctfit {

class EdgeModel {
 public:
  static constexpr int kNumBasis = 5;

  // sigma_px: total blur of the profile (> 0).
  explicit EdgeModel(double sigma_px);

  // The blurred basis functions at x (px), interpolated from a 0.01 px table.
  void Basis(double x, double out[kNumBasis]) const;
  // The same from the formulas (and the sqrt term's table).
  void ExactBasis(double x, double out[kNumBasis]) const;

  // Edge position within [center - search, center + search] for a profile
  // sampled at t = t0 + i * step; NaN samples are skipped. Returns NaN if the
  // fit is undetermined.
  double LocateEdge(const std::vector<double>& profile,
                    double t0,
                    double step,
                    double center,
                    double search,
                    double window) const;

 private:
  double sigma_;
  double table_x0_, table_step_;
  std::vector<double> sqrt_table_;   // K * sqrt(-x) H(-x), tabulated
  std::vector<double> basis_table_;  // all basis functions, kNumBasis per entry
};

}  // namespace ctfit
