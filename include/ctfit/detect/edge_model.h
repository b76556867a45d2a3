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
//
// Where the rim is unlit (n.l < 0 there) and the terminator lies g px inside
// it, the sphere between them is flat (ambient light only) and its shading
// starts at the terminator's kink: the inside terms become
//   a3 sqrt(-x - g) H(-x - g) + a4 (-x - g) H(-x - g).
// Near the rim n.l ~ d + l_z sqrt(-2 x / r) along the ray (d < 0 its
// in-plane part), so past the kink the shading grows like sqrt(-x) - sqrt(g):
// the two terms fit that to about 1.5% of its rise over a 5 px window for
// any g (g = 0 is the lit model). Without them a flat band and a kink within
// a blur's width of the rim pull the fitted edge by up to half a pixel.

#include <optional>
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

  // The edge of an unlit rim (the model with the flat band above) within
  // [center - search, center + search], g fitted with it: the terminator's
  // distance predicted from an estimated light (gap_guess_px > 0) is good to
  // tens of percent, and a g held there would tie the edge to the kink
  // rather than to the rim's own step. rim_z as RimZ's at the result, of the
  // step alone.
  struct UnlitEdge {
    double edge = 0.0, gap = 0.0, rim_z = 0.0;
  };
  std::optional<UnlitEdge> LocateUnlitEdge(const std::vector<double>& profile,
                                           double t0,
                                           double step,
                                           double center,
                                           double search,
                                           double window,
                                           double gap_guess_px) const;

  // How clearly the profile shows an edge at `edge` (terminator_px: the flat
  // band, 0 on a lit rim): the terms that change there (the step a1, and on a
  // lit rim the sqrt onset a3) over their standard errors, as one z (the root
  // of their Wald statistic), the noise taken from the fit's residuals, one
  // sample per noise-equivalent length of the blur. On a backdrop as dark as
  // an unlit rim's flat band there is no step, and the edge is undetermined.
  double RimZ(const std::vector<double>& profile,
              double t0,
              double step,
              double center,
              double window,
              double edge,
              double terminator_px) const;

 private:
  struct Window {
    std::vector<double> t, p;
    double step = 0.0;
  };
  struct WindowFit {
    double sse = 0.0, rim_z = 0.0;
  };
  Window Samples(const std::vector<double>& profile,
                 double t0,
                 double step,
                 double center,
                 double window) const;
  // rim_z only with want_z (it takes the inverse of the normal equations).
  WindowFit Fit(const Window& w, double e, double g, bool unlit, bool want_z) const;

  double sigma_;
  double table_x0_, table_step_;
  std::vector<double> sqrt_table_;   // K * sqrt(-x) H(-x), tabulated
  std::vector<double> basis_table_;  // all basis functions, kNumBasis per entry
};

}  // namespace ctfit
