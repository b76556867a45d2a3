#pragma once
// Fits one Cook-Torrance material to a list of observations with Ceres.
//
// Steps: select pixels (pixel_samples.h), start from a grid scan
// (initialize.h), minimise the sum of squared pixel residuals
// (pixel_block_residual.h) with Levenberg-Marquardt inside the parameter
// bounds, then estimate the parameters' covariance from the Jacobian at the
// optimum, scaled by the residual variance.

#include <Eigen/Core>
#include <array>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "ctfit/fit/initialize.h"
#include "ctfit/fit/observation.h"
#include "ctfit/fit/pixel_samples.h"
#include "ctfit/fit/pixel_use.h"
#include "ctfit/fit/robust_loss.h"
#include "ctfit/material/material.h"

namespace ctfit {

struct FitOptions {
  // The model fitted (brdf/models.h); gltf-pbr takes v.h for its Fresnel
  // whatever fresnel_angle says, and has no per-channel specular.
  ModelKind model = ModelKind::kCookTorrance;
  FresnelAngle fresnel_angle = FresnelAngle::kIncidence;
  FixedParameters fixed;            // held at the given values
  std::optional<Material> initial;  // start here instead of the grid scan
  PixelSelection selection;
  int max_iterations = 200;
  int num_threads = 0;  // 0: all cores
  int pixels_per_block = 256;
  bool compute_covariance = true;
  // Fit each observation's light direction with the material (--fit-light),
  // starting from Observation::light.
  bool fit_light = false;
  // ks per channel (--colored-specular, for metals) instead of one scalar;
  // then fixed[kParamKsG] and fixed[kParamKsB] may be given too.
  bool colored_specular = false;
  RobustLoss loss;  // applied per pixel residual
  // Fresnel identifiability (docs/conventions.md, "Verdicts"): unless eta
  // is fixed or free_eta, the fit first asks whether the pixels determine
  // eta, and where they do not it holds eta at eta_prior and reports ks F(c),
  // the specular reflectance the pixels do determine.
  double eta_prior = 1.5;
  bool free_eta = false;
  // Uncertainty of each given light direction, RMS angle in degrees; its
  // effect on the parameters enters their sigmas (with the circles'
  // Observation::sphere_covariance). 0: exact.
  double light_sigma_deg = 0.5;
  // Called with a progress line (iteration, cost, elapsed) while the fit runs
  // longer than a second; nothing if empty.
  std::function<void(const std::string&)> progress;

  // Throws std::invalid_argument naming the offending option.
  void Check() const;
};

// What a fit says of each parameter.
enum class ParameterStatus {
  kFitted,       // determined by the pixels; sigma says how well
  kFixed,        // held by the user (--fix)
  kPrior,        // held at a stated prior: these pixels do not determine it
  kConditional,  // fitted, but its value rests on a prior-held parameter
                 // (ks with eta at its prior: ks F(c) is what is measured)
  kBound,        // held at its bound 0: the pixels would take it below
  kAmbiguous,    // fitted, but another value fits the pixels alike
};
const char* ParameterStatusName(ParameterStatus status);

// Whether the pixels determine eta, from its uncertainty at the start (noise
// and geometry): chi^2 of eta = 1.2 and eta = 3 against the start's estimate
// in the optimiser's variable r = (eta - 1)/(eta + 1).
struct EtaDecision {
  bool tested = false;
  bool determined = true;
  double sigma_r = 0.0;  // total; infinity where the covariance is singular
  double chi2_low = 0.0, chi2_high = 0.0;
  double threshold = 0.0;
};

struct FitResult {
  Material material;
  std::array<ParameterStatus, kNumMaterialParameters> status{};
  EtaDecision eta_decision;
  // The same test at the solution, where eta was fitted (if it fails there,
  // the fit holds eta at its prior after all and says so).
  EtaDecision eta_check;
  double eta_prior = 0.0;  // the value eta is held at where status is kPrior
  // The measured specular reflectance ks_c F(c_ref, eta) per channel, at
  // the Fresnel cosine c_ref = v.h of the first observation's light (where
  // n = h); what the pixels determine where eta is not. Zero sigma if ks is held.
  double reference_cosine = 1.0;
  Eigen::Vector3d specular_reflectance = Eigen::Vector3d::Zero();
  Eigen::Vector3d specular_reflectance_sigma = Eigen::Vector3d::Zero();
  // Other etas that fit the pixels alike (within the decision's threshold),
  // besides the one reported; status kAmbiguous where there are any.
  std::vector<double> eta_roots;
  bool converged = false;  // Ceres converged (not: ran out of iterations)
  // sigma's two parts: pixel noise and the held geometry (circles, given
  // lights); sigma^2 = noise^2 + geometry^2.
  MaterialVector sigma_noise{};
  // Correlations from pixel noise alone: the degeneracies of the model on
  // these pixels (the geometry's part moves all parameters along one
  // direction and is no reason to hold one of them).
  Eigen::Matrix<double, kNumMaterialParameters, kNumMaterialParameters> noise_correlation =
      Eigen::Matrix<double, kNumMaterialParameters, kNumMaterialParameters>::Zero();
  MaterialVector sigma_geometry{};
  double circle_sigma_px = 0.0;  // largest per-coordinate sigma of the circles measured
  // The circles estimated with the material, per observation, and how far
  // they moved from the measured ones (dcx, dcy, dr), px; rounds of the fit.
  std::vector<Circle> circles;
  std::vector<Eigen::Vector3d> circle_offset;
  std::vector<Eigen::Vector3d>
      circle_sigma;  // of the estimated circles (cx, cy, r), px; zero where exact
  int circle_rounds = 1;
  // The values held in the fit (--fix'ed and prior), for the warnings.
  FixedParameters held_for_warnings;
  double light_sigma_deg_used =
      0.0;                 // given lights' RMS angle sigma used, degrees (0 with fitted lights)
  MaterialVector start{};  // where the optimiser started
  std::vector<int> fixed;  // indices of held parameters (not the tied ks_g, ks_b of scalar ks)
  // Standard deviations (0 for held parameters) and correlations; valid only
  // if covariance_ok.
  MaterialVector sigma{};
  Eigen::Matrix<double, kNumMaterialParameters, kNumMaterialParameters> correlation;
  bool covariance_ok = false;

  size_t pixels = 0;    // camera pixels used
  size_t samples = 0;   // residual samples: pixels, or fewer where aggregated
  int aggregation = 1;  // k of the k x k blocks smooth regions were averaged in (1: none)
  size_t aggregated_blocks = 0;
  size_t saturated_pixels = 0;  // of `pixels`, saturated ones fitted as censored (lower bounds)
  // The highlight's core at the fitted material: pixels where D is within
  // 1/e of its peak (tan d < m, d the angle between n and h), and of those
  // the saturated ones; and the core's width in pixels, about 2 m r h_z, on
  // the largest sphere (min over lights of h_z).
  // Of the light the fitted model sends to the camera over the used pixels
  // (luminance), the specular term's share: sum ks S / sum (ks S + kd max(n.l, 0)).
  double specular_fraction = 0.0;
  // The other transfer function (DiagnoseToneCurve): the relative RMS of
  // the start's best grid cell with the pixels decoded as they were, over
  // the same with the other decoding (sRGB for linear, linear for sRGB).
  // Above 1 the other decoding explains them better; 0 where it was not
  // tried (float input, or too few pixels).
  double tone_ratio = 0.0;
  size_t tone_pixels = 0;
  size_t highlight_pixels = 0;
  size_t highlight_saturated = 0;
  double highlight_width_px = 0.0;
  int iterations = 0;
  std::string termination;    // Ceres' termination type, lower case
  bool usable = false;        // converged (or ran out of iterations) to finite values
  double initial_cost = 0.0;  // Ceres cost 1/2 sum r^2 at the start
  double final_cost = 0.0;
  double rmse = 0.0;     // sqrt(mean r^2) over all residuals, linear units
  double seconds = 0.0;  // wall time of selection + scan + solve + covariance
  // Where the time went: pixel selection, grid scan, polish of the
  // candidates, footprints, the final solve(s), covariance; wall seconds.
  struct Timing {
    double select = 0, scan = 0, polish = 0, footprints = 0, solve = 0, covariance = 0;
    double eta = 0;       // the eta decision at the start (before: within solve)
    double diagnose = 0;  // the highlight's and the tone curve's checks
  } timing;
  int grid_cells = 0;
  size_t footprint_pixels = 0;        // pixels predicted as their footprint's mean
  double footprint_tolerance = 0.0;   // the one used: the selection's, or more where noise hides it
  std::vector<std::string> warnings;  // each says what is wrong and what to do
  // Per observation: the light direction used (fitted with fit_light, else as
  // given), and with fit_light its standard deviation, degrees (RMS angle;
  // 0 if the covariance failed).
  std::vector<Eigen::Vector3d> lights;
  std::vector<double> light_sigma_deg;
  // Per observation: the pixels the final solve used, and why the others
  // near the sphere were left out (for the report).
  std::vector<PixelUseMap> pixel_use;
};

// Thrown where the sphere's pixels carry nothing to fit: none usable, or
// all one value within their noise (black, constant).
struct NoSignalError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

// Throws std::invalid_argument for unusable input (no observations, no pixels).
FitResult FitMaterial(const std::vector<Observation>& observations, const FitOptions& options);

}  // namespace ctfit
