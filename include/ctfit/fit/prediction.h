#pragma once
// How well a material predicts pictures: the residuals of the model against
// observations it may not have been fitted to (cross-validation: fit some
// images of a capture, predict the rest).

#include <cstddef>
#include <vector>

#include "ctfit/fit/observation.h"
#include "ctfit/fit/pixel_samples.h"
#include "ctfit/material/material.h"

namespace ctfit {

struct PredictionError {
  size_t pixels = 0;
  double rmse = 0.0;           // sqrt(mean r^2) over the 3 channels of every pixel, linear units
  double relative_rmse = 0.0;  // sqrt(sum r^2 / sum I^2): the error as a fraction of the signal
};

// The residuals exactly as a fit sees them (pixel_block_residual.h): the same
// pixel selection, footprints and censoring of saturated pixels, no robust
// loss. Throws std::invalid_argument if no pixel is usable.
PredictionError EvaluatePrediction(const std::vector<Observation>& observations,
                                   const Material& material,
                                   const PixelSelection& selection = {});

}  // namespace ctfit
