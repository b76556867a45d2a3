#pragma once
// A starting point for the fit that needs no user input.
//
// For fixed (m, eta) the model I_c = ambient_c + kd_c (n.l) + ks_c S(m, eta) is
// linear in (ks, kd, ambient) (ks one scalar, or per channel with
// colored_specular). So scan a grid of (m, eta), solve the linear part
// by least squares (non-negative, with any --fix'ed values held) in each cell,
// and start from the cell with the smallest squared error. The nonlinear fit
// then starts in the right basin instead of wherever a fixed guess puts it.

#include <array>
#include <optional>
#include <vector>

#include "ctfit/fit/pixel_samples.h"
#include "ctfit/material/material.h"

namespace ctfit {

// A value per parameter that is held fixed, nothing for those fitted.
using FixedParameters = std::array<std::optional<double>, kNumMaterialParameters>;

struct GridScanResult {
  MaterialVector start;
  double sse = 0.0;  // squared error of the start over the scanned pixels
  // Local minima of the profile of the squared error over eta (with m and the
  // linear part at their best for each eta), best first; start is the first.
  std::vector<std::pair<double, MaterialVector>> candidates;
  int cells = 0;      // (m, eta) cells evaluated
  size_t pixels = 0;  // pixels scanned (a subsample of large inputs)
};

// Throws std::invalid_argument if there are no pixels.
GridScanResult InitializeByGridScan(const std::vector<PixelSamples>& samples,
                                    const FixedParameters& fixed,
                                    FresnelAngle angle,
                                    bool colored_specular = false,
                                    ModelKind model = ModelKind::kCookTorrance);

// Solves min |A x - b|^2 over the linear parameters (ks, kd, ambient) with
// x >= 0 and fixed entries held, given per-pixel diffuse cosine and specular
// factor; exposed for tests. Returns the squared error.
double SolveLinearPart(const std::vector<double>& diffuse,
                       const std::vector<double>& specular,
                       const std::vector<double>& value,
                       const FixedParameters& fixed,
                       MaterialVector* params,
                       bool colored_specular = false);

}  // namespace ctfit
