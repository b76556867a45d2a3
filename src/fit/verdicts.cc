// Each parameter's verdict and the fit's warnings (fit_state.h,
// docs/conventions.md "Verdicts"): what the pixels determine, and what a user
// should do where they do not.
#include <algorithm>
#include <cmath>
#include <functional>
#include <sstream>

#include "fit_state.h"

namespace ctfit::fit_internal {
namespace {

using IsFixed = std::function<bool(int)>;

// What each part of the warnings reads: the fit's inputs, which parameters
// were held, the fitted material's vector, and the result it adds to.
struct WarningContext {
  const std::vector<Observation>& observations;
  const FitOptions& options;
  const IsFixed& is_fixed;
  const MaterialVector& p;
  FitResult* result;
};

// Eta not determined by one light at the half angle, or with several roots.
void WarnEta(const WarningContext& context) {
  const auto& [observations, options, is_fixed, p, result] = context;
  if (options.fresnel_angle == FresnelAngle::kHalf && observations.size() == 1 &&
      !is_fixed(kParamEta)) {
    result->warnings.push_back(
        "eta is not determined: with one light and fresnel angle 'half', v.h is the same at "
        "every pixel, so only ks*F is measured; drop --free-eta to hold it at its prior, or add "
        "lights");
  }
  if (!result->eta_roots.empty()) {
    std::ostringstream s;
    s << "eta has more than one root: " << result->material.eta;
    for (double e : result->eta_roots) s << " and " << e;
    s << " fit these pixels alike (a light near the camera sees F only near normal incidence); "
         "add a light at a wider angle, or hold eta with --fix";
    result->warnings.push_back(s.str());
  }
}

// Parameters that ended on a bound of the model's domain.
void WarnAtLimit(const WarningContext& context) {
  const auto& [observations, options, is_fixed, p, result] = context;
  const bool colored = options.colored_specular;
  std::vector<int> at_limit;
  for (int i = 0; i < kNumMaterialParameters; ++i) {
    if (is_fixed(i) || IsNotAParameter(i, colored, options.model)) continue;
    const double lo = MaterialLowerBound(i, options.model),
                 hi = MaterialUpperBound(i, options.model);
    const double span = std::isfinite(hi) ? hi - lo : 1.0;
    if ((std::abs(p[i] - lo) < 1e-9 * span && lo > 0) ||
        (std::isfinite(hi) && hi - p[i] < 1e-9 * span)) {
      at_limit.push_back(i);
    }
  }
  for (const std::string& n : GroupByParameter(at_limit, colored, options.model)) {
    result->warnings.push_back(n +
                               " ended at its bound; the data do not support a value inside "
                               "the model's range: check the light, the circle and the colorspace");
  }
}

// Resolution and exposure of the highlight, which alone measures m, eta
// and ks (only when there is a specular term to speak of).
void WarnHighlight(const WarningContext& context) {
  const auto& [observations, options, is_fixed, p, result] = context;
  if (result->material.ks.maxCoeff() > 0 && !is_fixed(kParamM)) {
    constexpr double kMinHighlightWidthPx = 4.0;
    if (result->highlight_width_px < kMinHighlightWidthPx) {
      std::ostringstream s;
      s << "the highlight is only " << result->highlight_width_px
        << " px wide (m = " << result->material.m
        << "): m, eta and ks rest on a few pixels and on the circle's sub-pixel accuracy; "
           "photograph a larger "
           "sphere (or from closer)";
      result->warnings.push_back(s.str());
    }
    constexpr size_t kMinUnsaturatedHighlightPixels = 20;
    const size_t unsaturated = result->highlight_pixels - result->highlight_saturated;
    if (result->highlight_pixels > 0 &&
        (unsaturated < kMinUnsaturatedHighlightPixels ||
         result->highlight_saturated * 2 > result->highlight_pixels)) {
      std::ostringstream s;
      s << "only " << unsaturated << " of the highlight's " << result->highlight_pixels
        << " core pixels are unsaturated: its peak, and so ks and m, are inferred from lower "
           "bounds; lower the "
           "exposure (or bracket it)";
      result->warnings.push_back(s.str());
    }
  }
}

// A solve that stopped early, or a covariance without full rank.
void WarnSolve(const WarningContext& context) {
  const auto& [observations, options, is_fixed, p, result] = context;
  if (!result->converged) {
    result->warnings.push_back(
        "the optimiser stopped (" + result->termination +
        ") before converging: the numbers are not a fit; raise --max-iterations, or "
        "check the light, the circle and the colorspace");
  }
  if (options.compute_covariance && !result->covariance_ok) {
    result->warnings.push_back(
        "the covariance is rank deficient: some parameters are not "
        "determined by these pixels; hold them with --fix or add lights");
  }
}

// Correlations that leave a parameter poorly determined.
void WarnCorrelations(const WarningContext& context) {
  const auto& [observations, options, is_fixed, p, result] = context;
  const bool colored = options.colored_specular;
  auto name = [&](int i) { return std::string(MaterialParameterName(i, colored, options.model)); };
  if (result->covariance_ok) {
    // Strong correlation alone is normal here (eta and ks always trade off
    // somewhat); it matters when it leaves a parameter poorly determined.
    constexpr double kCorrelationLimit = 0.99;
    constexpr double kRelativeSigmaLimit = 0.05;
    auto loose = [&](int i) {
      return p[i] != 0 && result->sigma_noise[i] > kRelativeSigmaLimit * std::abs(p[i]);
    };
    for (int i = 0; i < kNumMaterialParameters; ++i) {
      if (IsNotAParameter(i, colored, options.model) || is_fixed(i)) continue;
      for (int j = i + 1; j < kNumMaterialParameters; ++j) {
        if (IsNotAParameter(j, colored, options.model) || is_fixed(j)) continue;
        if (std::abs(result->noise_correlation(i, j)) > kCorrelationLimit &&
            (loose(i) || loose(j))) {
          std::ostringstream s;
          s << name(i) << " and " << name(j) << " are correlated "
            << result->noise_correlation(i, j) << " and not both determined to 5% (sigma "
            << result->sigma[i] << ", " << result->sigma[j]
            << "): hold one with --fix or add lights";
          result->warnings.push_back(s.str());
        }
      }
    }
  }
}

}  // namespace

// The verdict per parameter (docs/conventions.md, "Verdicts").
// The other decoding explains the pixels much better (DiagnoseToneCurve):
// the tone curve is likely wrong, and the option that swaps it is named.
void WarnToneCurve(const WarningContext& context) {
  const auto& [observations, options, is_fixed, p, result] = context;
  constexpr double kMinToneRatio = 1.25;
  if (result->tone_pixels == 0 || result->tone_ratio < kMinToneRatio) return;
  const bool srgb =
      observations.front().image && observations.front().image->decoded_as == Colorspace::kSrgb;
  std::ostringstream s;
  s.precision(3);
  s << "the tone curve looks wrong: these pixels were decoded as " << (srgb ? "sRGB" : "linear")
    << ", and decoded as " << (srgb ? "linear" : "sRGB") << " the model explains them "
    << result->tone_ratio << "x better (relative RMS); if the file holds "
    << (srgb ? "linear values" : "sRGB-encoded values (most 8-bit photos)") << ", fit it with "
    << (srgb ? "--colorspace linear" : "--colorspace srgb");
  result->warnings.push_back(s.str());
}

void AssignStatus(const FixedParameters& user_fixed,
                  const FixedParameters& held,
                  const std::vector<int>& at_bound,
                  bool colored,
                  FitResult* result) {
  // A second root within 3 sigma of the solution is the same basin.
  std::vector<double> roots;
  for (double e : result->eta_roots) {
    if (!result->covariance_ok || std::abs(e - result->material.eta) > 3 * result->sigma[kParamEta])
      roots.push_back(e);
  }
  result->eta_roots = roots;
  const bool eta_prior = held[kParamEta] && !user_fixed[kParamEta];
  const ModelKind model = result->material.model;
  for (int i = 0; i < kNumMaterialParameters; ++i) {
    const bool is_ks = i == kParamKs || i == kParamKsG || i == kParamKsB || i == kParamKs2;
    ParameterStatus s = ParameterStatus::kFitted;
    if (!ModelUsesSlot(model, i)) {
      s = ParameterStatus::kFixed;  // not a parameter: never reported
    } else if (user_fixed[i] || (IsNotAParameter(i, colored, model) && user_fixed[kParamKs])) {
      s = ParameterStatus::kFixed;
    } else if (i == kParamEta && eta_prior) {
      s = ParameterStatus::kPrior;
    } else if (std::find(at_bound.begin(), at_bound.end(), i) != at_bound.end() ||
               (IsNotAParameter(i, colored, model) &&
                std::find(at_bound.begin(), at_bound.end(), int(kParamKs)) != at_bound.end())) {
      s = ParameterStatus::kBound;
    } else if (is_ks && eta_prior) {
      s = ParameterStatus::kConditional;
    } else if (i == kParamEta && !result->eta_roots.empty()) {
      s = ParameterStatus::kAmbiguous;
    }
    result->status[i] = s;
  }
}

void AddWarnings(const std::vector<Observation>& observations,
                 const FitOptions& options,
                 const FixedParameters& fixed,
                 FitResult* result) {
  const MaterialVector p = result->material.ToVector();
  const IsFixed is_fixed = [&](int i) { return fixed[i].has_value(); };
  const WarningContext context{observations, options, is_fixed, p, result};
  for (auto* part :
       {WarnEta, WarnAtLimit, WarnHighlight, WarnSolve, WarnCorrelations, WarnToneCurve})
    part(context);
}

}  // namespace ctfit::fit_internal
