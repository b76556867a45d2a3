#include "ctfit/fit/fit_material.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "ctfit/fit/covariance.h"
#include "ctfit/fit/fast_pixel_block_residual.h"
#include "ctfit/fit/large_selection.h"
#include "ctfit/fit/pixel_block_residual.h"
#include "ctfit/geometry/sphere.h"
#include "ctfit/image/color.h"
#include "ctfit/util/parse.h"
#include "eta_decision.h"
#include "geometry_uncertainty.h"
#include "material_problem.h"
#include "signal_check.h"

namespace ctfit {
namespace {

using fit_internal::MaterialProblem;
using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Progress lines for fits that run longer than a second.
class ProgressCallback : public ceres::IterationCallback {
 public:
  ProgressCallback(std::function<void(const std::string&)> sink, Clock::time_point t0)
      : sink_(std::move(sink)), t0_(t0) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& it) override {
    const double elapsed = SecondsSince(t0_);
    if (elapsed > 1.0 && elapsed - last_ > 0.5) {
      last_ = elapsed;
      char line[160];
      std::snprintf(line,
                    sizeof(line),
                    "iteration %d  cost %.6g  elapsed %.1f s",
                    it.iteration,
                    it.cost,
                    elapsed);
      sink_(line);
    }
    return ceres::SOLVER_CONTINUE;
  }

 private:
  std::function<void(const std::string&)> sink_;
  Clock::time_point t0_;
  double last_ = 0.0;
};

// "kd", "kd (r, b)", "ambient", "ks (g)": parameters named once each, with
// the channels among `indices` where not all three are.
std::vector<std::string> GroupByParameter(const std::vector<int>& indices, bool colored) {
  std::vector<std::string> out;
  for (const ParameterGroup& g : ParameterGroups(colored)) {
    std::vector<std::string> channels;
    for (size_t c = 0; c < g.slots.size(); ++c) {
      if (std::find(indices.begin(), indices.end(), g.slots[c]) != indices.end())
        channels.push_back(std::string(1, "rgb"[c]));
    }
    if (channels.empty()) continue;
    std::string name = g.name;
    if (g.slots.size() == 3 && channels.size() < 3) {
      name += " (";
      for (size_t c = 0; c < channels.size(); ++c) name += (c ? ", " : "") + channels[c];
      name += ")";
    }
    out.push_back(name);
  }
  return out;
}

// The circles' and given lights' uncertainty, as the geometry Jacobian wants it.
fit_internal::GeometryPrior MakeGeometryPrior(const std::vector<Observation>& observations,
                                              const FitOptions& options) {
  fit_internal::GeometryPrior prior;
  for (const Observation& o : observations) prior.circle_covariance.push_back(o.sphere_covariance);
  prior.lights_fitted = options.fit_light;
  prior.light_sigma_rad = options.light_sigma_deg * M_PI / 180.0;
  return prior;
}

// ks_c F(c_ref, eta) and its sigma from the material covariance `cp`.
// F at c_ref = v.h, where n = h and both Fresnel cosines agree.
void SpecularReflectance(const MaterialVector& p,
                         const MaterialMatrix& cp,
                         bool colored,
                         FitResult* result) {
  const double c_ref = result->reference_cosine;
  const double f = FresnelDielectric(c_ref, p[kParamEta]);
  const double step = 1e-6 * p[kParamEta];
  const double df = (FresnelDielectric(c_ref, p[kParamEta] + step) -
                     FresnelDielectric(c_ref, p[kParamEta] - step)) /
                    (2 * step);
  for (int c = 0; c < 3; ++c) {
    const int ks = colored ? KsParameter(c) : kParamKs;
    result->specular_reflectance[c] = p[ks] * f;
    // d(ks F) = F dks + ks F' deta.
    const double var = f * f * cp(ks, ks) + 2 * f * p[ks] * df * cp(ks, kParamEta) +
                       p[ks] * p[ks] * df * df * cp(kParamEta, kParamEta);
    result->specular_reflectance_sigma[c] = var > 0 ? std::sqrt(var) : 0.0;
  }
}

// The verdict per parameter (docs/conventions.md, "Verdicts").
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
  for (int i = 0; i < kNumMaterialParameters; ++i) {
    const bool is_ks = i == kParamKs || i == kParamKsG || i == kParamKsB;
    ParameterStatus s = ParameterStatus::kFitted;
    if (user_fixed[i] || (IsTiedParameter(i, colored) && user_fixed[kParamKs])) {
      s = ParameterStatus::kFixed;
    } else if (i == kParamEta && eta_prior) {
      s = ParameterStatus::kPrior;
    } else if (std::find(at_bound.begin(), at_bound.end(), i) != at_bound.end() ||
               (IsTiedParameter(i, colored) &&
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
  auto is_fixed = [&](int i) { return fixed[i].has_value(); };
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
  const bool colored = options.colored_specular;
  auto name = [&](int i) { return std::string(MaterialParameterName(i, colored)); };
  std::vector<int> at_limit;
  for (int i = 0; i < kNumMaterialParameters; ++i) {
    if (is_fixed(i) || IsTiedParameter(i, colored)) continue;
    const double lo = MaterialLowerBound(i), hi = MaterialUpperBound(i);
    const double span = std::isfinite(hi) ? hi - lo : 1.0;
    if ((std::abs(p[i] - lo) < 1e-9 * span && lo > 0) ||
        (std::isfinite(hi) && hi - p[i] < 1e-9 * span)) {
      at_limit.push_back(i);
    }
  }
  for (const std::string& n : GroupByParameter(at_limit, colored)) {
    result->warnings.push_back(n +
                               " ended at its bound; the data do not support a value inside "
                               "the model's range: check the light, the circle and the colorspace");
  }
  // Resolution and exposure of the highlight, which alone measures m, eta
  // and ks (only when there is a specular term to speak of).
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
  if (result->covariance_ok) {
    // Strong correlation alone is normal here (eta and ks always trade off
    // somewhat); it matters when it leaves a parameter poorly determined.
    constexpr double kCorrelationLimit = 0.99;
    constexpr double kRelativeSigmaLimit = 0.05;
    auto loose = [&](int i) {
      return p[i] != 0 && result->sigma_noise[i] > kRelativeSigmaLimit * std::abs(p[i]);
    };
    for (int i = 0; i < kNumMaterialParameters; ++i) {
      if (IsTiedParameter(i, colored) || is_fixed(i)) continue;
      for (int j = i + 1; j < kNumMaterialParameters; ++j) {
        if (IsTiedParameter(j, colored) || is_fixed(j)) continue;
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

const char* ParameterStatusName(ParameterStatus status) {
  switch (status) {
    case ParameterStatus::kFitted:
      return "fitted";
    case ParameterStatus::kFixed:
      return "fixed";
    case ParameterStatus::kPrior:
      return "prior";
    case ParameterStatus::kConditional:
      return "conditional";
    case ParameterStatus::kBound:
      return "bound";
    case ParameterStatus::kAmbiguous:
      return "ambiguous";
  }
  return "fitted";
}

void FitOptions::Check() const {
  if (max_iterations < 0) throw std::invalid_argument("max iterations must be >= 0");
  if (pixels_per_block < 1) throw std::invalid_argument("pixels per block must be >= 1");
  if (!(selection.rim_fraction > 0.0 && selection.rim_fraction <= 1.0)) {
    throw std::invalid_argument("rim fraction must be in (0, 1]");
  }
  for (int i = 0; i < kNumMaterialParameters; ++i) {
    if (!fixed[i]) continue;
    if (IsTiedParameter(i, colored_specular)) {
      throw std::invalid_argument(std::string("--fix ") + MaterialParameterName(i) +
                                  " needs --colored-specular (with scalar ks, fix ks)");
    }
    const double v = *fixed[i];
    if (!std::isfinite(v) || v < MaterialLowerBound(i) || v > MaterialUpperBound(i)) {
      std::ostringstream s;
      s << "--fix " << MaterialParameterName(i, colored_specular) << "=" << v << " is outside ["
        << MaterialLowerBound(i) << ", " << MaterialUpperBound(i) << "]";
      throw std::invalid_argument(s.str());
    }
  }
  if (initial) {
    initial->Check();
    if (initial->colored_specular && !colored_specular) {
      throw std::invalid_argument(
          "the starting material has ks per channel: fit it with --colored-specular");
    }
  }
  loss.Check();
  if (!(eta_prior >= kMinEta && eta_prior <= kMaxEta)) {
    std::ostringstream s;
    s << "--eta-prior " << eta_prior << " is outside [" << kMinEta << ", " << kMaxEta << "]";
    throw std::invalid_argument(s.str());
  }
  if (!(light_sigma_deg >= 0 && light_sigma_deg <= 90))
    throw std::invalid_argument("--light-sigma must be in [0, 90] degrees");
}

namespace {

// What a later round of the circle refinement takes from the round before:
// its material as the start and its verdict on eta; and how far the circles
// have moved from their measured values.
struct Round {
  Clock::time_point started = Clock::now();  // of the whole fit, for progress lines
  std::optional<Material> start;
  std::optional<EtaDecision> eta_decision;
  std::vector<Eigen::Vector3d> circle_offset;
  // Out: the Gauss-Newton step of each estimated circle, its first
  // observation, and the circles' posterior covariance.
  Eigen::VectorXd circle_step;
  std::vector<size_t> circle_owner;
  Eigen::MatrixXd circle_covariance;
};

FitResult FitRound(const std::vector<Observation>& observations,
                   const FitOptions& options,
                   Round* round) {
  const Clock::time_point t0 = Clock::now();
  // The held values: --fix'ed ones, and eta where it is held at its prior.
  FixedParameters fixed = options.fixed;
  if (observations.empty()) throw std::invalid_argument("no observations to fit");

  // The fitted lights, when they are fitted: unit 3-vectors, one per
  // observation, starting where the observations say.
  std::vector<Eigen::Vector3d> lights;
  for (const Observation& o : observations) lights.push_back(o.light.normalized());
  auto pointers = [&](std::vector<Eigen::Vector3d>& values) {
    std::vector<double*> out;
    if (options.fit_light) {
      for (Eigen::Vector3d& v : values) out.push_back(v.data());
    }
    return out;
  };

  // Beyond about a million pixels, smooth regions are area-averaged in k x k
  // blocks (the highlight stays at full resolution), so the solve's cost
  // stops growing with the image; and such inputs are never held pixel by
  // pixel (large_selection.h): the start comes from a grid of the pixels
  // and the brightest ones, the solve from one pass that aggregates.
  const size_t aggregate_above = options.selection.max_full_resolution_pixels;
  size_t candidates = 0;
  for (const Observation& o : observations)
    candidates += CountCandidatePixels(o, options.selection);
  const bool large = aggregate_above > 0 && candidates > aggregate_above;
  constexpr double kSubsetPixels =
      250000;  // the start's grid: ample for the scan's 40k and the polish's 8k
  const int subset_stride =
      large ? std::max(1, int(std::sqrt(double(candidates) / kSubsetPixels))) : 1;
  const double subset_bright = std::min(0.01, 20000.0 / std::max(1.0, double(candidates)));

  std::vector<PixelSamples> samples;
  size_t total = 0;
  auto select_pixels = [&] {
    samples.clear();
    total = 0;
    for (size_t k = 0; k < observations.size(); ++k) {
      Observation o = observations[k];
      o.light = lights[k];
      samples.push_back(
          large ? SelectPixelSubset(o, int(k), options.selection, subset_stride, subset_bright)
                : SelectPixels(o, int(k), options.selection));
      total += samples.back().size();
    }
  };
  Clock::time_point phase = Clock::now();
  auto lap = [&phase](double* into) {
    const Clock::time_point now = Clock::now();
    *into += std::chrono::duration<double>(now - phase).count();
    phase = now;
  };
  FitResult::Timing timing;
  select_pixels();
  lap(&timing.select);
  if (total == 0) {
    throw NoSignalError(
        "no signal on the sphere: nothing to fit (no usable pixel inside it: all saturated, "
        "outside the image or non-finite)");
  }
  // The footprint tolerance where noise hides what a finer one would fix:
  // the base tolerance serves near-noiseless pictures (renders), and a
  // hundredth of the noise, up to 1e-4 of the value, noisy ones (photos),
  // whose fits it makes several times cheaper (fewer pixels integrated).
  PixelSelection selection = options.selection;
  double signal_level = 0.0;  // median luminance of the selection
  {
    const fit_internal::SignalLevel signal = fit_internal::MeasureSignal(samples);
    signal_level = signal.level;
    constexpr double kNoisyTolerance = 1e-4;
    if (signal.level > 0) {
      selection.footprint_tolerance =
          std::max(selection.footprint_tolerance,
                   std::min(kNoisyTolerance, 0.01 * signal.noise / signal.level));
    }
    if (!signal.HasSignal()) {
      std::ostringstream s;
      s << "no signal on the sphere: nothing to fit (its pixels span " << signal.spread
        << " in luminance, noise " << signal.noise << "; black, constant or all clipped?)";
      throw NoSignalError(s.str());
    }
  }
  if (total < kNumMaterialParameters) {
    throw std::invalid_argument("only " + std::to_string(total) +
                                " usable pixels inside the sphere (saturated, outside the "
                                "image or non-finite); check the circle and the exposure");
  }

  FitResult result;
  result.pixels = total;
  const bool colored = options.colored_specular;
  // Held in the optimiser: the --fix'ed parameters, and with scalar ks the
  // ks_g and ks_b slots (copies of ks_r, parameterization.h).
  std::vector<int> held_always;
  for (int i = 0; i < kNumMaterialParameters; ++i) {
    if (fixed[i]) result.fixed.push_back(i);
    if (fixed[i] || IsTiedParameter(i, colored)) held_always.push_back(i);
  }
  const bool ks_free = !fixed[kParamKs] && (!colored || (!fixed[kParamKsG] && !fixed[kParamKsB]));
  const int threads = options.num_threads > 0
                          ? options.num_threads
                          : std::max(1, int(std::thread::hardware_concurrency()));
  MaterialProblem::Settings settings{
      options.fresnel_angle, size_t(options.pixels_per_block), threads, options.loss};
  // A later round of the circle refinement starts at the last round's
  // solution, which the circle's small step moves by a fraction of a sigma:
  // it need not crawl along the eta-ks valley to round-off.
  if (round->start) settings.function_tolerance = 1e-7;
  Parameterization parameterization(samples.front().v_dot_h, !fixed[kParamEta], ks_free, colored);

  // The start. With fitted lights the grid scan sees the pixels under the
  // starting lights, which may be degrees off (a broad lobe's highlight is not
  // where n = h exactly); a scan under wrong lights can pick the wrong eta
  // basin (eta 100 for a truth of 2, measured). So scan, polish material and
  // lights together, and scan again under the polished lights until they
  // stop moving.
  std::vector<MaterialVector> starts;
  std::vector<double> polished_cost;  // per start, on the polish subsample
  double polish_variance = 0.0;       // residual variance of the best polish
  size_t polish_pixels = 0;
  size_t best_start = 0;
  const std::optional<Material> initial = round->start ? round->start : options.initial;
  const bool decide_eta = !fixed[kParamEta] && !options.free_eta && !round->eta_decision;
  const int passes = options.fit_light && !initial ? 3 : 1;
  for (int pass = 0; pass < passes; ++pass) {
    if (pass > 0) {
      select_pixels();
      lap(&timing.select);
      parameterization =
          Parameterization(samples.front().v_dot_h, !fixed[kParamEta], ks_free, colored);
    }
    starts.clear();
    if (initial) {
      starts.push_back(initial->ToVector());
    } else {
      const GridScanResult scan =
          InitializeByGridScan(samples, fixed, options.fresnel_angle, colored);
      result.grid_cells += scan.cells;
      constexpr size_t kMaxStarts = 3;
      for (size_t k = 0; k < std::min(kMaxStarts, scan.candidates.size()); ++k) {
        starts.push_back(scan.candidates[k].second);
      }
    }
    for (MaterialVector& start : starts) {
      for (int i = 0; i < kNumMaterialParameters; ++i) {
        if (fixed[i]) start[i] = *fixed[i];
        start[i] = std::min(std::max(start[i], MaterialLowerBound(i)), MaterialUpperBound(i));
      }
      if (!colored) start[kParamKsG] = start[kParamKsB] = start[kParamKs];
    }
    lap(&timing.scan);
    // Several basins (or lights to settle): polish each candidate on a
    // subsample and keep the best, then solve at full resolution from it.
    best_start = 0;
    double moved_deg = 0.0;
    // The eta decision below is taken at a polished start, so polish then too.
    polished_cost.assign(starts.size(), std::numeric_limits<double>::infinity());
    if (starts.size() > 1 || options.fit_light || decide_eta) {
      constexpr size_t kPolishPixels = 8000;
      const std::vector<PixelSamples> polish_samples = Subsample(samples, kPolishPixels);
      double best_cost = std::numeric_limits<double>::infinity();
      const std::vector<Eigen::Vector3d> initial_lights = lights;
      size_t polish_residuals = 0;
      for (const PixelSamples& p : polish_samples) polish_residuals += 3 * p.size();
      polish_pixels = polish_residuals / 3;
      for (size_t k = 0; k < starts.size(); ++k) {
        MaterialVector x = parameterization.FromMaterial(starts[k]);
        std::vector<Eigen::Vector3d> candidate_lights = initial_lights;
        MaterialProblem polish(polish_samples,
                               parameterization,
                               held_always,
                               settings,
                               x.data(),
                               pointers(candidate_lights));
        const ceres::Solver::Summary summary = polish.Solve(50, nullptr);
        polished_cost[k] = summary.final_cost;
        const MaterialVector polished = parameterization.ToMaterial(x);
        if (summary.final_cost < best_cost) {
          best_cost = summary.final_cost;
          best_start = k;
          for (size_t o = 0; o < lights.size(); ++o) lights[o] = candidate_lights[o].normalized();
          polish_variance =
              2.0 * summary.final_cost /
              std::max(1.0, double(polish_residuals) - double(kNumMaterialParameters));
        }
        starts[k] = polished;
      }
      for (size_t o = 0; o < lights.size(); ++o) {
        moved_deg = std::max(moved_deg, AngleBetweenDegrees(lights[o], initial_lights[o]));
      }
    }
    lap(&timing.polish);
    constexpr double kSettledDegrees = 0.05;
    if (moved_deg < kSettledDegrees) break;
  }
  if (options.fit_light && !large) select_pixels();  // under the polished lights (large: below)
  lap(&timing.select);
  result.pixels = total;
  result.start = starts[best_start];
  // Pixel footprints are decided at the start material: after the scan, so
  // the highlight's width is known.
  const Material start_material =
      Material::FromVector(starts[best_start], options.fresnel_angle, colored);
  if (large) {
    const int k = int(std::ceil(std::sqrt(double(candidates) / double(aggregate_above)) * 1.5));
    result.pixels = 0;
    for (size_t o = 0; o < samples.size(); ++o) {
      Observation at_start = observations[o];
      at_start.light = lights[o];  // moved by the polish if the lights are fitted
      AggregatedSelection a = SelectAggregatedPixels(
          at_start, int(o), selection, start_material, k, selection.footprint_tolerance);
      samples[o] = std::move(a.samples);
      result.pixels += a.pixels;
      result.saturated_pixels += a.saturated_pixels;
      result.aggregated_blocks += a.aggregated_blocks;
    }
    result.aggregation = k;
  } else {
    for (const PixelSamples& s : samples) {
      result.saturated_pixels +=
          size_t(std::count(s.censored.begin(), s.censored.end(), uint8_t(1)));
    }
  }
  size_t sample_count = 0;
  for (const PixelSamples& s : samples) sample_count += s.size();
  result.samples = sample_count;
  for (size_t k = 0; k < samples.size(); ++k) {
    Observation at_start = observations[k];
    at_start.light = lights[k];  // moved by the polish if the lights are fitted
    result.footprint_pixels += AddPixelFootprints(at_start, start_material, selection, &samples[k]);
  }
  lap(&timing.footprints);

  // Does this capture determine eta? If not, hold it at its prior, with the
  // specular amplitude ks F(c_ref) the pixels do fix kept as it was.
  fit_internal::GeometryPrior prior = MakeGeometryPrior(observations, options);
  prior.circle_offset = round->circle_offset;
  const std::vector<Eigen::Vector3d> no_lights;
  if (round->eta_decision) result.eta_decision = *round->eta_decision;
  if (decide_eta) {
    const fit_internal::FitView view{
        samples, observations, lights, prior, parameterization, held_always, settings};
    result.eta_decision = fit_internal::DecideEta(view,
                                                  parameterization.FromMaterial(starts[best_start]),
                                                  options.fit_light ? lights : no_lights);
  }
  if (result.eta_decision.tested) {
    if (!result.eta_decision.determined) {
      MaterialVector& start = starts[best_start];
      const double c_ref = parameterization.reference_cosine();
      const double ratio =
          FresnelDielectric(c_ref, start[kParamEta]) / FresnelDielectric(c_ref, options.eta_prior);
      if (ks_free) {
        for (int c = 0; c < 3; ++c) start[KsParameter(c)] *= ratio;
      }
      start[kParamEta] = options.eta_prior;
      fixed[kParamEta] = options.eta_prior;
      held_always.push_back(kParamEta);
      std::sort(held_always.begin(), held_always.end());
      parameterization = Parameterization(c_ref, false, ks_free, colored);
      result.eta_prior = options.eta_prior;
    } else if (starts.size() > 1 && polish_variance > 0) {
      // Other basins of the eta profile that fit the polish's pixels alike.
      for (size_t k = 0; k < starts.size(); ++k) {
        if (k == best_start) continue;
        // The polish saw a subsample: the whole capture separates the roots
        // by about as many times more as it has pixels.
        const double chi2 = 2.0 * (polished_cost[k] - polished_cost[best_start]) / polish_variance *
                            (double(sample_count) / std::max(1.0, double(polish_pixels)));
        const double eta_k = starts[k][kParamEta], eta_best = starts[best_start][kParamEta];
        if (chi2 < fit_internal::kEtaChi2Threshold &&
            std::abs(eta_k - eta_best) > 0.05 * eta_best) {
          result.eta_roots.push_back(eta_k);
        }
      }
    }
  }
  MaterialVector variables = parameterization.FromMaterial(starts[best_start]);
  std::unique_ptr<ProgressCallback> callback;
  if (options.progress)
    callback = std::make_unique<ProgressCallback>(options.progress, round->started);

  // An active set for the non-negative linear parameters. Ceres' bounded
  // Levenberg-Marquardt crawls while a parameter presses on its bound (62
  // iterations on DiLiGenT's ball with ambient at 0, against 12 with it
  // held). So a parameter that starts at its bound is held there, and
  // released only if, at the solution, the cost falls as it rises (its
  // gradient is negative); then the problem is solved again.
  std::vector<int> at_bound;
  for (int i = kParamKs; i < kNumMaterialParameters; ++i) {
    if (!fixed[i] && !IsTiedParameter(i, colored) &&
        starts[best_start][i] <= MaterialLowerBound(i)) {
      at_bound.push_back(i);
    }
  }
  std::unique_ptr<MaterialProblem> full;
  ceres::Solver::Summary summary;
  std::vector<int> held;
  int total_iterations = 0;
  Eigen::Matrix<double, kNumMaterialParameters, 1> gradient =
      Eigen::Matrix<double, kNumMaterialParameters, 1>::Zero();
  Eigen::Matrix<double, kNumMaterialParameters, 1> curvature = gradient;
  for (int round = 0; round < 4; ++round) {
    held = held_always;
    held.insert(held.end(), at_bound.begin(), at_bound.end());
    std::sort(held.begin(), held.end());
    full = std::make_unique<MaterialProblem>(
        samples, parameterization, held, settings, variables.data(), pointers(lights));
    summary = full->Solve(std::max(1, options.max_iterations - total_iterations), callback.get());
    total_iterations += int(summary.iterations.size()) - 1;
    if (at_bound.empty()) break;
    gradient = CostGradient(full->problem(), variables.data(), threads, &curvature);
    const double tolerance = 1e-9 * std::max(1.0, summary.final_cost);
    const size_t before = at_bound.size();
    at_bound.erase(
        std::remove_if(
            at_bound.begin(), at_bound.end(), [&](int i) { return gradient[i] < -tolerance; }),
        at_bound.end());
    if (at_bound.size() == before) break;
  }
  lap(&timing.solve);
  ceres::Problem& problem = full->problem();
  double* block = variables.data();
  // Independent residuals: one per sample and channel. An aggregated sample
  // (a block's mean, weighted by its pixel count) carries its pixels'
  // information in J^T J but only one residual's worth of noise in the cost.
  // The variance of one residual, s^2 = 2 cost / (N - free parameters),
  // scales the covariance and judges the parameters held at 0.
  const double residual_count = 3.0 * double(sample_count);
  const int free_count = kNumMaterialParameters - int(held.size());
  const double residual_variance =
      2.0 * summary.final_cost / std::max(1.0, residual_count - free_count);
  // "Held at 0" is said only where the pixels would take the parameter below
  // 0 by more than twice its uncertainty: the Gauss-Newton step -g/H from 0
  // against sigma = sqrt(s^2 / H). A parameter whose truth is 0 (a render
  // without ambient) sits there by noise alone.
  // And only where that pull matters: a step below 0 of a thousandth of the
  // median pixel luminance is no black-level problem (a near-exact render's
  // footprint round-off pulls that far, far beyond its tiny noise).
  constexpr double kNegligiblePull = 1e-3;
  std::vector<int> pushed_below;  // held at 0 against the pixels' pull
  for (int i : at_bound) {
    const double h = curvature[i];
    const double step = h > 0 ? -gradient[i] / h : -std::numeric_limits<double>::infinity();
    if (h > 0 && step >= -2.0 * std::sqrt(residual_variance / h)) continue;
    if (h > 0 && step >= -kNegligiblePull * signal_level) continue;
    pushed_below.push_back(i);
  }
  if (!pushed_below.empty()) {
    // One line per parameter, naming its channels.
    for (const std::string& name : GroupByParameter(pushed_below, colored)) {
      result.warnings.push_back(
          name +
          " is held at 0: the pixels would have it negative (a black level offset, or "
          "light the model does not explain)");
    }
  }

  MaterialVector params = parameterization.ToMaterial(variables);
  for (int i = 0; i < kNumMaterialParameters; ++i) {
    if (fixed[i]) params[i] = *fixed[i];  // exactly, whatever the mapping
  }
  result.material = Material::FromVector(params, options.fresnel_angle, colored);
  result.iterations = total_iterations;
  result.termination = ToLower(ceres::TerminationTypeToString(summary.termination_type));
  result.initial_cost = summary.initial_cost;
  result.final_cost = summary.final_cost;
  result.rmse = std::sqrt(2.0 * summary.final_cost / residual_count);
  bool finite = std::isfinite(result.final_cost);
  for (double v : params) finite = finite && std::isfinite(v);
  result.usable = finite && (summary.termination_type == ceres::CONVERGENCE ||
                             summary.termination_type == ceres::NO_CONVERGENCE ||
                             summary.termination_type == ceres::USER_SUCCESS);

  result.converged = summary.termination_type == ceres::CONVERGENCE ||
                     summary.termination_type == ceres::USER_SUCCESS;
  result.correlation.setZero();
  result.reference_cosine = parameterization.reference_cosine();
  result.light_sigma_deg_used = prior.lights_fitted ? 0.0 : options.light_sigma_deg;
  for (const Eigen::Matrix3d& c : prior.circle_covariance) {
    result.circle_sigma_px = std::max(result.circle_sigma_px, std::sqrt(c.diagonal().maxCoeff()));
  }
  if (options.compute_covariance && result.usable && free_count > 0 &&
      residual_count > free_count) {
    const fit_internal::FitView view{
        samples, observations, lights, prior, parameterization, held, settings};
    GeometryJacobian geometry =
        fit_internal::ComputeGeometryJacobian(view, block, pointers(lights), &round->circle_owner);
    geometry.residual_variance = residual_variance;
    // Eta held at its prior: its spread propagates (eta_decision.h).
    std::vector<std::pair<int, double>> held_priors;
    if (fixed[kParamEta] && !options.fixed[kParamEta]) {
      const double slope = 0.5 * (1.0 + *fixed[kParamEta]) * (1.0 + *fixed[kParamEta]);  // deta/dr
      held_priors.push_back({kParamEta, std::pow(fit_internal::kEtaPriorSigmaR * slope, 2)});
    }
    const VariableCovariance cov = ComputeVariableCovariance(
        problem, block, held, threads, pointers(lights), &geometry, held_priors);
    if (cov.ok) {
      // From the optimiser's variables x to the material p: C_p = J C_x J^T.
      // The joint part (with the circles estimated) is for unit residual
      // variance: scaled by s^2; the given lights' part is absolute. The
      // split reported: pixel noise alone, and what the geometry adds.
      const auto jac = parameterization.Jacobian(variables);
      const MaterialMatrix noise = jac * cov.noise_only * jac.transpose() * residual_variance;
      const MaterialMatrix cp = jac * cov.covariance * jac.transpose() * residual_variance +
                                jac * cov.geometry_covariance * jac.transpose();
      bool ok = true;
      for (int i = 0; i < kNumMaterialParameters; ++i) {
        const double var = cp(i, i);
        result.sigma[i] = var > 0 ? std::sqrt(var) : 0.0;
        result.sigma_noise[i] = noise(i, i) > 0 ? std::sqrt(noise(i, i)) : 0.0;
        result.sigma_geometry[i] = var > noise(i, i) ? std::sqrt(var - noise(i, i)) : 0.0;
        const bool is_held = std::find(held.begin(), held.end(), i) != held.end();
        ok = ok && std::isfinite(var) && (is_held || var > 0);
      }
      for (int i = 0; i < kNumMaterialParameters; ++i) {
        for (int j = 0; j < kNumMaterialParameters; ++j) {
          const double d = cp(i, i) * cp(j, j);
          result.correlation(i, j) = d > 0 ? cp(i, j) / std::sqrt(d) : 0.0;
          const double dn = noise(i, i) * noise(j, j);
          result.noise_correlation(i, j) = dn > 0 ? noise(i, j) / std::sqrt(dn) : 0.0;
        }
      }
      result.covariance_ok = ok;
      for (size_t k = 0; k < cov.light_covariance.size(); ++k) {
        double var = cov.light_covariance[k].trace() * residual_variance;
        if (k < cov.light_geometry_covariance.size())
          var += cov.light_geometry_covariance[k].trace();
        result.light_sigma_deg.push_back(var > 0 ? std::sqrt(var) * 180.0 / M_PI : 0.0);
      }
      if (result.eta_decision.tested && !fixed[kParamEta]) {
        // The decision again, at the solution: a start can look determined
        // where the solution's own uncertainty says otherwise.
        result.eta_check = fit_internal::TestEta(params[kParamEta], cp(kParamEta, kParamEta));
      }
      // With eta at its prior, the prior's spread is in cp: ks F(c) moves
      // little with eta (that is why eta was not determined), but not nothing.
      SpecularReflectance(params, cp, colored, &result);
      round->circle_step = cov.geometry_step;
      round->circle_covariance = cov.geometry_estimate_covariance;
    }
  }
  if (!result.covariance_ok) SpecularReflectance(params, MaterialMatrix::Zero(), colored, &result);
  AssignStatus(options.fixed, fixed, at_bound, colored, &result);
  lap(&timing.covariance);
  result.timing = timing;
  for (Eigen::Vector3d& l : lights) l.normalize();
  result.lights = lights;
  // One pass over the samples at the fitted material: the specular term's
  // share of the light sent to the camera (luminance), and the highlight's
  // core for the warnings on resolution and exposure.
  {
    const Material& fitted = result.material;
    const double kd_luminance = Rec709Luminance(fitted.kd.x(), fitted.kd.y(), fitted.kd.z());
    const double ks_luminance = fitted.ks_luminance();
    const double tan_core = fitted.m;
    double specular = 0.0, diffuse = 0.0;
    for (const PixelSamples& s : samples) {
      // Per observation, not per pixel: its light and half vector.
      const Eigen::Vector3d& l = lights[size_t(s.observation)];
      const Eigen::Vector3d h = (l + kViewDirection).normalized();
      const Circle& circle = observations[size_t(s.observation)].sphere;
      result.highlight_width_px =
          std::max(result.highlight_width_px, 2.0 * fitted.m * circle.radius_px * h.z());
      for (size_t i = 0; i < s.size(); ++i) {
        const Eigen::Vector3d n(s.nx[i], s.ny[i], s.nz[i]);
        const ShadingCosines<double> c{n.dot(l), n.z(), n.dot(h), h.z()};
        const double w = s.Weight(i);
        specular += w * ks_luminance * CookTorranceS(c, fitted.m, fitted.eta, fitted.fresnel_angle);
        diffuse += w * kd_luminance * DiffuseCosine(c);
        if (c.n_dot_h <= 0 ||
            std::sqrt(std::max(0.0, 1 - c.n_dot_h * c.n_dot_h)) >= tan_core * c.n_dot_h)
          continue;
        ++result.highlight_pixels;
        result.highlight_saturated += s.censored[i];
      }
    }
    result.specular_fraction = specular + diffuse > 0 ? specular / (specular + diffuse) : 0.0;
  }
  if (options.fit_light && result.light_sigma_deg.size() != lights.size()) {
    result.light_sigma_deg.assign(lights.size(), 0.0);
  }
  result.seconds = SecondsSince(t0);
  result.held_for_warnings = fixed;
  result.footprint_tolerance = selection.footprint_tolerance;
  return result;
}

}  // namespace

FitResult FitMaterial(const std::vector<Observation>& observations, const FitOptions& options) {
  const Clock::time_point t0 = Clock::now();
  options.Check();
  if (observations.empty()) throw std::invalid_argument("no observations to fit");
  // The circles are estimated with the material (docs/conventions.md,
  // "Geometry"): fit at the measured circles, take the joint Gauss-Newton
  // step of the circles (the pixels against the measurement), and fit again
  // from there while the step is more than a tenth of the circle's sigma and
  // more than 0.01 px (less moves nothing a photograph resolves), 3 fits at
  // most: each step leaves an error second order in the last.
  constexpr int kMaxRounds = 3;
  constexpr double kSettledSigmas = 0.1;
  constexpr double kSettledPx = 0.01;
  std::vector<Observation> current = observations;
  Round round;
  round.circle_offset.assign(observations.size(), Eigen::Vector3d::Zero());
  FitResult result;
  int iterations = 0;
  bool fell_back = false;
  for (int k = 0;; ++k) {
    result = FitRound(current, options, &round);
    iterations += result.iterations;
    result.circle_rounds = k + 1;
    // Eta looked determined at the start, but the solution says otherwise
    // (or the solve crawled along the eta-ks valley without converging):
    // hold it at its prior after all, once.
    const bool eta_fitted = result.status[kParamEta] == ParameterStatus::kFitted ||
                            result.status[kParamEta] == ParameterStatus::kAmbiguous;
    if (!fell_back && eta_fitted && result.eta_decision.tested &&
        ((result.eta_check.tested && !result.eta_check.determined) || !result.converged)) {
      fell_back = true;
      round.eta_decision = result.eta_check.tested ? result.eta_check : result.eta_decision;
      round.eta_decision->determined = false;
      round.start = result.material;
      --k;  // not a round of the circles'
      continue;
    }
    const Eigen::VectorXd& step = round.circle_step;
    bool settled = step.size() == 0 || k + 1 >= kMaxRounds || !step.allFinite();
    for (int i = 0; i < step.size() && !settled; ++i) {
      if (std::abs(step[i]) > kSettledPx &&
          step[i] * step[i] > kSettledSigmas * kSettledSigmas * round.circle_covariance(i, i)) {
        break;
      }
      if (i + 1 == step.size()) settled = true;
    }
    if (settled) break;
    // Move each estimated circle, in every observation that shares it.
    for (size_t c = 0; c < round.circle_owner.size(); ++c) {
      const Circle old = current[round.circle_owner[c]].sphere;
      const Eigen::Vector3d d = step.segment<3>(3 * int(c));
      for (size_t o = 0; o < current.size(); ++o) {
        Circle& s = current[o].sphere;
        if (!SameCircle(s, old)) continue;
        s = {s.cx_px + d.x(), s.cy_px + d.y(), s.radius_px + d.z()};
        round.circle_offset[o] += d;
      }
    }
    for (size_t o = 0; o < current.size() && options.fit_light; ++o)
      current[o].light = result.lights[o];
    round.start = result.material;
    round.eta_decision = result.eta_decision;
  }
  result.iterations = iterations;
  for (size_t o = 0; o < current.size(); ++o) result.circles.push_back(current[o].sphere);
  result.circle_sigma.assign(current.size(), Eigen::Vector3d::Zero());
  for (size_t c = 0; c < round.circle_owner.size(); ++c) {
    if (round.circle_covariance.rows() < 3 * int(c) + 3) break;
    const Eigen::Vector3d sigma =
        round.circle_covariance.block<3, 3>(3 * c, 3 * c).diagonal().cwiseMax(0.0).cwiseSqrt();
    const Circle& owner = result.circles[round.circle_owner[c]];
    for (size_t o = 0; o < current.size(); ++o) {
      const Circle& s = result.circles[o];
      if (SameCircle(s, owner)) result.circle_sigma[o] = sigma;
    }
  }
  result.circle_offset = round.circle_offset;
  result.seconds = SecondsSince(t0);
  AddWarnings(current, options, result.held_for_warnings, &result);
  return result;
}

}  // namespace ctfit
