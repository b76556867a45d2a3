#include "ctfit/fit/fit_material.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <chrono>
#include <limits>
#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "ctfit/fit/covariance.h"
#include "ctfit/fit/fast_pixel_block_residual.h"
#include "ctfit/fit/large_selection.h"
#include "ctfit/geometry/sphere.h"
#include "ctfit/image/color.h"
#include "ctfit/fit/pixel_block_residual.h"
#include "ctfit/util/parse.h"

namespace ctfit {
namespace {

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
      std::snprintf(line, sizeof(line), "iteration %d  cost %.6g  elapsed %.1f s",
                    it.iteration, it.cost, elapsed);
      sink_(line);
    }
    return ceres::SOLVER_CONTINUE;
  }

 private:
  std::function<void(const std::string&)> sink_;
  Clock::time_point t0_;
  double last_ = 0.0;
};

// The least-squares problem over a set of pixels, in the optimiser's variables.
class MaterialProblem {
 public:
  struct Settings {
    FresnelAngle angle;
    size_t pixels_per_block;
    int threads;
    RobustLoss loss;
  };

  // lights: empty, or one unit 3-vector per observation, fitted on the
  // sphere. `fixed` may name the tied ks_g, ks_b slots of scalar ks: they are
  // not in the problem's material block (its first NumVariables() slots).
  MaterialProblem(const std::vector<PixelSamples>& samples,
                  const Parameterisation& parameterisation,
                  const std::vector<int>& fixed,
                  const Settings& settings,
                  double* variables,
                  const std::vector<double*>& lights = {})
      : settings_(settings), variables_(variables), lights_(lights) {
    const bool fit_light = !lights.empty();
    for (const PixelSamples& s : samples) {
      for (size_t begin = 0; begin < s.size(); begin += settings.pixels_per_block) {
        const size_t end = std::min(s.size(), begin + settings.pixels_per_block);
        // Given lights: the analytic-linear residual (same values, a third of
        // the cost); fitted lights: autodiff over both blocks.
        ceres::CostFunction* cost =
            fit_light ? PixelBlockResidual::Create(&s, begin, end, settings.angle, parameterisation, settings.loss, true)
                      : new FastPixelBlockResidual(&s, begin, end, settings.angle, parameterisation, settings.loss);
        if (fit_light) {
          problem_.AddResidualBlock(cost, nullptr, variables, lights.at(size_t(s.observation)));
        } else {
          problem_.AddResidualBlock(cost, nullptr, variables);
        }
      }
    }
    for (double* light : lights) {
      if (problem_.HasParameterBlock(light)) problem_.SetManifold(light, new ceres::SphereManifold<3>());
    }
    const int n = parameterisation.NumVariables();
    for (int i = 0; i < n; ++i) {
      problem_.SetParameterLowerBound(variables, i, parameterisation.LowerBound(i));
      if (std::isfinite(parameterisation.UpperBound(i))) {
        problem_.SetParameterUpperBound(variables, i, parameterisation.UpperBound(i));
      }
    }
    std::vector<int> held;
    for (int i : fixed) {
      if (i < n) held.push_back(i);
    }
    if (int(held.size()) == n) {
      problem_.SetParameterBlockConstant(variables);
    } else if (!held.empty()) {
      problem_.SetManifold(variables, new ceres::SubsetManifold(n, held));
    }
  }

  ceres::Solver::Summary Solve(int max_iterations, ceres::IterationCallback* callback) {
    ceres::Solver::Options solver;
    solver.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;  // tall, 9 columns
    if (!lights_.empty()) {
      // Each residual block touches one light: eliminate the lights first
      // (Schur complement), leaving the 9 x 9 material system. A dense
      // solver would form the whole (3 x pixels) x (9 + 3 x lights)
      // Jacobian: 1.4 s per iteration on DiLiGenT's 24 images, 10x slower.
      solver.linear_solver_type = ceres::DENSE_SCHUR;
      auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
      for (double* light : lights_) {
        if (problem_.HasParameterBlock(light)) ordering->AddElementToGroup(light, 0);
      }
      ordering->AddElementToGroup(variables_, 1);
      solver.linear_solver_ordering = ordering;
    }
    solver.max_num_iterations = max_iterations;
    solver.num_threads = settings_.threads;
    // Tight tolerances: noiseless round trips must recover parameters to 1e-4,
    // and an iteration is cheap next to a second fit.
    solver.function_tolerance = 1e-10;
    solver.gradient_tolerance = 1e-30;
    solver.parameter_tolerance = 1e-14;
    solver.logging_type = ceres::SILENT;
    if (callback) solver.callbacks.push_back(callback);
    ceres::Solver::Summary summary;
    ceres::Solve(solver, &problem_, &summary);
    return summary;
  }

  ceres::Problem& problem() { return problem_; }

 private:
  Settings settings_;
  double* variables_;
  std::vector<double*> lights_;
  ceres::Problem problem_;
};


void AddWarnings(const std::vector<Observation>& observations,
                 const FitOptions& options,
                 FitResult* result) {
  const MaterialVector p = result->material.ToVector();
  auto is_fixed = [&](int i) { return options.fixed[i].has_value(); };
  if (options.fresnel_angle == FresnelAngle::kHalf && observations.size() == 1 &&
      !is_fixed(kParamEta)) {
    result->warnings.push_back(
        "eta is not determined: with one light and fresnel angle 'half', v.h is the same at "
        "every pixel, so only ks*F is measured; hold eta with --fix eta=1.5 or add lights");
  }
  const bool colored = options.colored_specular;
  auto name = [&](int i) { return std::string(MaterialParameterName(i, colored)); };
  for (int i = 0; i < kNumMaterialParameters; ++i) {
    if (is_fixed(i) || IsTiedParameter(i, colored)) continue;
    const double lo = MaterialLowerBound(i), hi = MaterialUpperBound(i);
    const double span = std::isfinite(hi) ? hi - lo : 1.0;
    if ((std::abs(p[i] - lo) < 1e-9 * span && lo > 0) || (std::isfinite(hi) && hi - p[i] < 1e-9 * span)) {
      result->warnings.push_back(name(i) +
                                 " ended at its bound; the data do not support a value inside "
                                 "the model's range: check the light, the circle and the colorspace");
    }
  }
  // Resolution and exposure of the highlight, which alone measures m, eta
  // and ks (only when there is a specular term to speak of).
  if (result->material.ks.maxCoeff() > 0 && !is_fixed(kParamM)) {
    constexpr double kMinHighlightWidthPx = 4.0;
    if (result->highlight_width_px < kMinHighlightWidthPx) {
      std::ostringstream s;
      s << "the highlight is only " << result->highlight_width_px << " px wide (m = " << result->material.m
        << "): m, eta and ks rest on a few pixels and on the circle's sub-pixel accuracy; photograph a larger "
           "sphere (or from closer)";
      result->warnings.push_back(s.str());
    }
    constexpr size_t kMinUnsaturatedHighlightPixels = 20;
    const size_t unsaturated = result->highlight_pixels - result->highlight_saturated;
    if (result->highlight_pixels > 0 &&
        (unsaturated < kMinUnsaturatedHighlightPixels || result->highlight_saturated * 2 > result->highlight_pixels)) {
      std::ostringstream s;
      s << "only " << unsaturated << " of the highlight's " << result->highlight_pixels
        << " core pixels are unsaturated: its peak, and so ks and m, are inferred from lower bounds; lower the "
           "exposure (or bracket it)";
      result->warnings.push_back(s.str());
    }
  }
  if (result->termination == "no_convergence") {
    result->warnings.push_back("the optimiser stopped at --max-iterations before converging; "
                               "raise --max-iterations");
  }
  if (options.compute_covariance && !result->covariance_ok) {
    result->warnings.push_back("the covariance is rank deficient: some parameters are not "
                               "determined by these pixels; hold them with --fix or add lights");
  }
  if (result->covariance_ok) {
    // Strong correlation alone is normal here (eta and ks always trade off
    // somewhat); it matters when it leaves a parameter poorly determined.
    constexpr double kCorrelationLimit = 0.99;
    constexpr double kRelativeSigmaLimit = 0.05;
    auto loose = [&](int i) { return p[i] != 0 && result->sigma[i] > kRelativeSigmaLimit * std::abs(p[i]); };
    for (int i = 0; i < kNumMaterialParameters; ++i) {
      if (IsTiedParameter(i, colored)) continue;
      for (int j = i + 1; j < kNumMaterialParameters; ++j) {
        if (IsTiedParameter(j, colored)) continue;
        if (std::abs(result->correlation(i, j)) > kCorrelationLimit && (loose(i) || loose(j))) {
          std::ostringstream s;
          s << name(i) << " and " << name(j) << " are correlated "
            << result->correlation(i, j) << " and not both determined to 5% (sigma " << result->sigma[i]
            << ", " << result->sigma[j] << "): hold one with --fix or add lights";
          result->warnings.push_back(s.str());
        }
      }
    }
  }
}

}  // namespace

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
      throw std::invalid_argument("the starting material has ks per channel: fit it with --colored-specular");
    }
  }
  loss.Check();
}

FitResult FitMaterial(const std::vector<Observation>& observations, const FitOptions& options) {
  const Clock::time_point t0 = Clock::now();
  options.Check();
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
  for (const Observation& o : observations) candidates += CountCandidatePixels(o, options.selection);
  const bool large = aggregate_above > 0 && candidates > aggregate_above;
  constexpr double kSubsetPixels = 250000;  // the start's grid: ample for the scan's 40k and the polish's 8k
  const int subset_stride = large ? std::max(1, int(std::sqrt(double(candidates) / kSubsetPixels))) : 1;
  const double subset_bright = std::min(0.01, 20000.0 / std::max(1.0, double(candidates)));

  std::vector<PixelSamples> samples;
  size_t total = 0;
  auto select_pixels = [&] {
    samples.clear();
    total = 0;
    for (size_t k = 0; k < observations.size(); ++k) {
      Observation o = observations[k];
      o.light = lights[k];
      samples.push_back(large ? SelectPixelSubset(o, int(k), options.selection, subset_stride, subset_bright)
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
  if (total < kNumMaterialParameters) {
    throw std::invalid_argument("only " + std::to_string(total) +
                                " usable pixels inside the sphere (saturated, outside the "
                                "image or non-finite); check the circle and the exposure");
  }

  FitResult result;
  result.pixels = total;
  const bool colored = options.colored_specular;
  // Held in the optimiser: the --fix'ed parameters, and with scalar ks the
  // ks_g and ks_b slots (copies of ks_r, parameterisation.h).
  std::vector<int> held_always;
  for (int i = 0; i < kNumMaterialParameters; ++i) {
    if (options.fixed[i]) result.fixed.push_back(i);
    if (options.fixed[i] || IsTiedParameter(i, colored)) held_always.push_back(i);
  }
  const bool ks_free = !options.fixed[kParamKs] && (!colored || (!options.fixed[kParamKsG] && !options.fixed[kParamKsB]));
  const int threads = options.num_threads > 0
                          ? options.num_threads
                          : std::max(1, int(std::thread::hardware_concurrency()));
  MaterialProblem::Settings settings{options.fresnel_angle, size_t(options.pixels_per_block), threads,
                                     options.loss};
  Parameterisation parameterisation(samples.front().v_dot_h, !options.fixed[kParamEta], ks_free, colored);

  // The start. With fitted lights the grid scan sees the pixels under the
  // starting lights, which may be degrees off (a broad lobe's highlight is not
  // where n = h exactly); a scan under wrong lights can pick the wrong eta
  // basin (eta 100 for a truth of 2, measured). So scan, polish material and
  // lights together, and scan again under the polished lights until they
  // stop moving.
  std::vector<MaterialVector> starts;
  size_t best_start = 0;
  const int passes = options.fit_light && !options.initial ? 3 : 1;
  for (int pass = 0; pass < passes; ++pass) {
    if (pass > 0) {
      select_pixels();
      lap(&timing.select);
      parameterisation = Parameterisation(samples.front().v_dot_h, !options.fixed[kParamEta], ks_free, colored);
    }
    starts.clear();
    if (options.initial) {
      starts.push_back(options.initial->ToVector());
    } else {
      const GridScanResult scan = InitializeByGridScan(samples, options.fixed, options.fresnel_angle, colored);
      result.grid_cells += scan.cells;
      constexpr size_t kMaxStarts = 3;
      for (size_t k = 0; k < std::min(kMaxStarts, scan.candidates.size()); ++k) {
        starts.push_back(scan.candidates[k].second);
      }
    }
    for (MaterialVector& start : starts) {
      for (int i = 0; i < kNumMaterialParameters; ++i) {
        if (options.fixed[i]) start[i] = *options.fixed[i];
        start[i] = std::min(std::max(start[i], MaterialLowerBound(i)), MaterialUpperBound(i));
      }
      if (!colored) start[kParamKsG] = start[kParamKsB] = start[kParamKs];
    }
    lap(&timing.scan);
    // Several basins (or lights to settle): polish each candidate on a
    // subsample and keep the best, then solve at full resolution from it.
    best_start = 0;
    double moved_deg = 0.0;
    if (starts.size() > 1 || options.fit_light) {
      constexpr size_t kPolishPixels = 8000;
      const std::vector<PixelSamples> polish_samples = Subsample(samples, kPolishPixels);
      double best_cost = std::numeric_limits<double>::infinity();
      const std::vector<Eigen::Vector3d> initial_lights = lights;
      for (size_t k = 0; k < starts.size(); ++k) {
        MaterialVector x = parameterisation.FromMaterial(starts[k]);
        std::vector<Eigen::Vector3d> candidate_lights = initial_lights;
        MaterialProblem polish(polish_samples, parameterisation, held_always, settings, x.data(),
                               pointers(candidate_lights));
        const ceres::Solver::Summary summary = polish.Solve(50, nullptr);
        if (summary.final_cost < best_cost) {
          best_cost = summary.final_cost;
          best_start = k;
          starts[k] = parameterisation.ToMaterial(x);
          for (size_t o = 0; o < lights.size(); ++o) lights[o] = candidate_lights[o].normalized();
        }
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
  const Material start_material = Material::FromVector(starts[best_start], options.fresnel_angle, colored);
  if (large) {
    const int k = int(std::ceil(std::sqrt(double(candidates) / double(aggregate_above)) * 1.5));
    result.pixels = 0;
    for (size_t o = 0; o < samples.size(); ++o) {
      Observation at_start = observations[o];
      at_start.light = lights[o];  // moved by the polish if the lights are fitted
      AggregatedSelection a = SelectAggregatedPixels(at_start, int(o), options.selection, start_material, k,
                                                     options.selection.footprint_tolerance);
      samples[o] = std::move(a.samples);
      result.pixels += a.pixels;
      result.saturated_pixels += a.saturated_pixels;
      result.aggregated_blocks += a.aggregated_blocks;
    }
    result.aggregation = k;
  } else {
    for (const PixelSamples& s : samples) {
      result.saturated_pixels += size_t(std::count(s.censored.begin(), s.censored.end(), uint8_t(1)));
    }
  }
  size_t sample_count = 0;
  for (const PixelSamples& s : samples) sample_count += s.size();
  result.samples = sample_count;
  for (size_t k = 0; k < samples.size(); ++k) {
    Observation at_start = observations[k];
    at_start.light = lights[k];  // moved by the polish if the lights are fitted
    result.footprint_pixels += AddPixelFootprints(at_start, start_material, options.selection, &samples[k]);
  }
  lap(&timing.footprints);
  MaterialVector variables = parameterisation.FromMaterial(starts[best_start]);
  std::unique_ptr<ProgressCallback> callback;
  if (options.progress) callback = std::make_unique<ProgressCallback>(options.progress, t0);

  // An active set for the non-negative linear parameters. Ceres' bounded
  // Levenberg-Marquardt crawls while a parameter presses on its bound (62
  // iterations on DiLiGenT's ball with ambient at 0, against 12 with it
  // held). So a parameter that starts at its bound is held there, and
  // released only if, at the solution, the cost falls as it rises (its
  // gradient is negative); then the problem is solved again.
  std::vector<int> at_bound;
  for (int i = kParamKs; i < kNumMaterialParameters; ++i) {
    if (!options.fixed[i] && !IsTiedParameter(i, colored) && starts[best_start][i] <= MaterialLowerBound(i)) {
      at_bound.push_back(i);
    }
  }
  std::unique_ptr<MaterialProblem> full;
  ceres::Solver::Summary summary;
  std::vector<int> held;
  int total_iterations = 0;
  Eigen::Matrix<double, kNumMaterialParameters, 1> gradient = Eigen::Matrix<double, kNumMaterialParameters, 1>::Zero();
  Eigen::Matrix<double, kNumMaterialParameters, 1> curvature = gradient;
  for (int round = 0; round < 4; ++round) {
    held = held_always;
    held.insert(held.end(), at_bound.begin(), at_bound.end());
    std::sort(held.begin(), held.end());
    full = std::make_unique<MaterialProblem>(samples, parameterisation, held, settings, variables.data(),
                                             pointers(lights));
    summary = full->Solve(std::max(1, options.max_iterations - total_iterations), callback.get());
    total_iterations += int(summary.iterations.size()) - 1;
    if (at_bound.empty()) break;
    gradient = CostGradient(full->problem(), variables.data(), threads, &curvature);
    const double tolerance = 1e-9 * std::max(1.0, summary.final_cost);
    const size_t before = at_bound.size();
    at_bound.erase(std::remove_if(at_bound.begin(), at_bound.end(),
                                  [&](int i) { return gradient[i] < -tolerance; }),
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
  const double residual_variance = 2.0 * summary.final_cost / std::max(1.0, residual_count - free_count);
  // "Held at 0" is said only where the pixels would take the parameter below
  // 0 by more than twice its uncertainty: the Gauss-Newton step -g/H from 0
  // against sigma = sqrt(s^2 / H). A parameter whose truth is 0 (a render
  // without ambient) sits there by noise alone.
  for (int i : at_bound) {
    const double h = curvature[i];
    const double step = h > 0 ? -gradient[i] / h : -std::numeric_limits<double>::infinity();
    if (h > 0 && step >= -2.0 * std::sqrt(residual_variance / h)) continue;
    result.warnings.push_back(std::string(MaterialParameterName(i, colored)) +
                              " is held at 0: the pixels would have it negative (a black level offset, or "
                              "light the model does not explain)");
  }

  MaterialVector params = parameterisation.ToMaterial(variables);
  for (int i = 0; i < kNumMaterialParameters; ++i) {
    if (options.fixed[i]) params[i] = *options.fixed[i];  // exactly, whatever the mapping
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

  result.correlation.setZero();
  if (options.compute_covariance && result.usable && free_count > 0 && residual_count > free_count) {
    const VariableCovariance cov = ComputeVariableCovariance(problem, block, held, threads, pointers(lights));
    if (cov.ok) {
      // From the optimiser's variables x to the material p: C_p = J C_x J^T.
      const auto jac = parameterisation.Jacobian(variables);
      const MaterialMatrix cp = jac * cov.covariance * jac.transpose();
      const double* c = cp.data();  // symmetric: storage order does not matter
      // The covariance is for unit residual variance; scale by s^2.
      const double variance = residual_variance;
      bool ok = true;
      for (int i = 0; i < kNumMaterialParameters; ++i) {
        const double var = c[i * kNumMaterialParameters + i] * variance;
        result.sigma[i] = var > 0 ? std::sqrt(var) : 0.0;
        const bool is_held = std::find(held.begin(), held.end(), i) != held.end();
        ok = ok && std::isfinite(var) && (is_held || var > 0);
      }
      for (int i = 0; i < kNumMaterialParameters; ++i) {
        for (int j = 0; j < kNumMaterialParameters; ++j) {
          const double d = c[i * kNumMaterialParameters + i] * c[j * kNumMaterialParameters + j];
          result.correlation(i, j) = d > 0 ? c[i * kNumMaterialParameters + j] / std::sqrt(d) : 0.0;
        }
      }
      result.covariance_ok = ok;
      for (const Eigen::Matrix2d& light : cov.light_covariance) {
        const double var = light.trace() * variance;
        result.light_sigma_deg.push_back(var > 0 ? std::sqrt(var) * 180.0 / M_PI : 0.0);
      }
    }
  }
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
      result.highlight_width_px = std::max(result.highlight_width_px, 2.0 * fitted.m * circle.radius_px * h.z());
      for (size_t i = 0; i < s.size(); ++i) {
        const Eigen::Vector3d n(s.nx[i], s.ny[i], s.nz[i]);
        const ShadingCosines<double> c{n.dot(l), n.z(), n.dot(h), h.z()};
        const double w = s.Weight(i);
        specular += w * ks_luminance * CookTorranceS(c, fitted.m, fitted.eta, fitted.fresnel_angle);
        diffuse += w * kd_luminance * DiffuseCosine(c);
        if (c.n_dot_h <= 0 || std::sqrt(std::max(0.0, 1 - c.n_dot_h * c.n_dot_h)) >= tan_core * c.n_dot_h) continue;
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
  AddWarnings(observations, options, &result);
  return result;
}

}  // namespace ctfit
