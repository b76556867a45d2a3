#pragma once
// Fits one Cook-Torrance material to a list of observations with Ceres.
//
// Steps: select pixels (pixel_samples.h), start from a grid scan
// (initialize.h), minimise the sum of squared pixel residuals
// (pixel_block_residual.h) with Levenberg-Marquardt inside the parameter
// bounds, then estimate the parameters' covariance from the Jacobian at the
// optimum, scaled by the residual variance.

#include <Eigen/Core>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "ctfit/fit/initialize.h"
#include "ctfit/fit/observation.h"
#include "ctfit/fit/pixel_samples.h"
#include "ctfit/fit/robust_loss.h"
#include "ctfit/material/material.h"

namespace ctfit {

struct FitOptions {
  FresnelAngle fresnel_angle = FresnelAngle::kIncidence;
  FixedParameters fixed;             // held at the given values
  std::optional<Material> initial;   // start here instead of the grid scan
  PixelSelection selection;
  int max_iterations = 200;
  int num_threads = 0;               // 0: all cores
  int pixels_per_block = 256;
  bool compute_covariance = true;
  // Fit each observation's light direction with the material (--fit-light),
  // starting from Observation::light.
  bool fit_light = false;
  // ks per channel (--colored-specular, for metals) instead of one scalar;
  // then fixed[kParamKsG] and fixed[kParamKsB] may be given too.
  bool colored_specular = false;
  RobustLoss loss;                   // applied per pixel residual
  // Called with a progress line (iteration, cost, elapsed) while the fit runs
  // longer than a second; nothing if empty.
  std::function<void(const std::string&)> progress;

  // Throws std::invalid_argument naming the offending option.
  void Check() const;
};

struct FitResult {
  Material material;
  MaterialVector start{};            // where the optimiser started
  std::vector<int> fixed;            // indices of held parameters (not the tied ks_g, ks_b of scalar ks)
  // Standard deviations (0 for held parameters) and correlations; valid only
  // if covariance_ok.
  MaterialVector sigma{};
  Eigen::Matrix<double, kNumMaterialParameters, kNumMaterialParameters> correlation;
  bool covariance_ok = false;

  size_t pixels = 0;                 // camera pixels used
  size_t samples = 0;                // residual samples: pixels, or fewer where aggregated
  int aggregation = 1;               // k of the k x k blocks smooth regions were averaged in (1: none)
  size_t aggregated_blocks = 0;
  size_t saturated_pixels = 0;       // of `pixels`, saturated ones fitted as censored (lower bounds)
  // The highlight's core at the fitted material: pixels where D is within
  // 1/e of its peak (tan d < m, d the angle between n and h), and of those
  // the saturated ones; and the core's width in pixels, about 2 m r h_z, on
  // the largest sphere (min over lights of h_z).
  // Of the light the fitted model sends to the camera over the used pixels
  // (luminance), the specular term's share: sum ks S / sum (ks S + kd max(n.l, 0)).
  double specular_fraction = 0.0;
  size_t highlight_pixels = 0;
  size_t highlight_saturated = 0;
  double highlight_width_px = 0.0;
  int iterations = 0;
  std::string termination;           // Ceres' termination type, lower case
  bool usable = false;               // converged (or ran out of iterations) to finite values
  double initial_cost = 0.0;         // Ceres cost 1/2 sum r^2 at the start
  double final_cost = 0.0;
  double rmse = 0.0;                 // sqrt(mean r^2) over all residuals, linear units
  double seconds = 0.0;              // wall time of selection + scan + solve + covariance
  // Where the time went: pixel selection, grid scan, polish of the
  // candidates, footprints, the final solve(s), covariance; wall seconds.
  struct Timing {
    double select = 0, scan = 0, polish = 0, footprints = 0, solve = 0, covariance = 0;
  } timing;
  int grid_cells = 0;
  size_t footprint_pixels = 0;       // pixels predicted as their footprint's mean
  std::vector<std::string> warnings; // each says what is wrong and what to do
  // Per observation: the light direction used (fitted with fit_light, else as
  // given), and with fit_light its standard deviation, degrees (RMS angle;
  // 0 if the covariance failed).
  std::vector<Eigen::Vector3d> lights;
  std::vector<double> light_sigma_deg;
};

// Throws std::invalid_argument for unusable input (no observations, no pixels).
FitResult FitMaterial(const std::vector<Observation>& observations, const FitOptions& options);

}  // namespace ctfit
