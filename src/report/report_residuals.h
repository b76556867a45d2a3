#pragma once
// The fit's own residuals for the report's residual panel (fit_report.h):
// per pixel, exactly as the fit computes them (pixel_block_residual.h:
// footprint means where a pixel's shading curves, censoring of saturated
// pixels, no robust loss), so a sharp highlight's pixels are not judged by
// their centre value alone.

#include <vector>

#include "ctfit/fit/observation.h"
#include "ctfit/material/material.h"

namespace ctfit::report_internal {

// Input minus fit, luminance per unit light, over the circle's bounding box.
struct ResidualMap {
  int col0 = 0, row0 = 0, width = 0, height = 0;
  std::vector<float> luminance;  // NaN where no pixel was evaluated

  // NaN outside the box or where nothing was evaluated.
  float At(int col, int row) const;
};

// Every pixel inside `observation`'s circle at `material`.
ResidualMap FitResiduals(const Observation& observation, const Material& material);

}  // namespace ctfit::report_internal
