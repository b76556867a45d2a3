// The Ceres problem of a fit: residual blocks over runs of pixels, bounds,
// held slots and the solver's options (material_problem.h).
#include "material_problem.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <thread>

#include "ctfit/brdf/models.h"
#include "ctfit/fit/fast_pixel_block_residual.h"
#include "ctfit/fit/gram_root_cost.h"
#include "ctfit/fit/pixel_block_residual.h"

namespace ctfit::fit_internal {

namespace {

// The cost function of samples [begin, end) of s. Given lights: the
// analytic-linear residual (same values, cheaper); fitted lights: autodiff
// over both blocks.
ceres::CostFunction* BlockCost(const PixelSamples& s,
                               size_t begin,
                               size_t end,
                               const Parameterization& parameterization,
                               const MaterialProblem::Settings& settings,
                               bool fit_light) {
  return VisitModel(parameterization.model(), [&](auto model) -> ceres::CostFunction* {
    using Model = decltype(model);
    const PixelBlockSpan<Model> span(
        &s, begin, end, settings.angle, parameterization, settings.loss);
    if (fit_light) return PixelBlockResidualT<Model>::Create(span, true);
    return new FastPixelBlockResidualT<Model>(span);
  });
}

}  // namespace

MaterialProblem::MaterialProblem(const std::vector<PixelSamples>& samples,
                                 const Parameterization& parameterization,
                                 const std::vector<int>& fixed,
                                 const Settings& settings,
                                 double* variables,
                                 const std::vector<double*>& lights)
    : settings_(settings), variables_(variables), lights_(lights) {
  const bool fit_light = !lights.empty();
  for (const PixelSamples& s : samples) {
    for (size_t begin = 0; begin < s.size(); begin += settings.pixels_per_block) {
      const size_t end = std::min(s.size(), begin + settings.pixels_per_block);
      ceres::CostFunction* cost = BlockCost(s, begin, end, parameterization, settings, fit_light);
      if (fit_light) {
        problem_.AddResidualBlock(cost, nullptr, variables, lights.at(size_t(s.observation)));
      } else {
        problem_.AddResidualBlock(cost, nullptr, variables);
        // The solver's view of the same block: its normal equations'
        // square root (gram_root_cost.h), 10 rows instead of 768.
        solve_problem_.AddResidualBlock(new GramRootCost(cost), nullptr, variables);
      }
    }
  }
  for (double* light : lights) {
    if (problem_.HasParameterBlock(light))
      problem_.SetManifold(light, new ceres::SphereManifold<3>());
  }
  Bound(parameterization, fixed, &problem_);
  if (!fit_light && solve_problem_.HasParameterBlock(variables))
    Bound(parameterization, fixed, &solve_problem_);
}

void MaterialProblem::Bound(const Parameterization& parameterization,
                            const std::vector<int>& fixed,
                            ceres::Problem* problem) {
  if (!problem->HasParameterBlock(variables_)) return;
  const int n = parameterization.NumVariables();
  for (int i = 0; i < n; ++i) {
    problem->SetParameterLowerBound(variables_, i, parameterization.LowerBound(i));
    if (std::isfinite(parameterization.UpperBound(i))) {
      problem->SetParameterUpperBound(variables_, i, parameterization.UpperBound(i));
    }
  }
  std::vector<int> held;
  for (int i : fixed) {
    if (i < n) held.push_back(i);
  }
  if (int(held.size()) == n) {
    problem->SetParameterBlockConstant(variables_);
  } else if (!held.empty()) {
    problem->SetManifold(variables_, new ceres::SubsetManifold(n, held));
  }
}

ceres::Solver::Summary MaterialProblem::Solve(int max_iterations,
                                              ceres::IterationCallback* callback) {
  ceres::Solver::Options solver;
  solver.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;  // tall, 9 columns
  if (!lights_.empty()) {
    // Each residual block touches one light: eliminate the lights first
    // (Schur complement), leaving the 9 x 9 material system. A dense
    // solver would form the whole (3 x pixels) x (9 + 3 x lights)
    // Jacobian, which grows with every image.
    solver.linear_solver_type = ceres::DENSE_SCHUR;
    auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
    for (double* light : lights_) {
      if (problem_.HasParameterBlock(light)) ordering->AddElementToGroup(light, 0);
    }
    ordering->AddElementToGroup(variables_, 1);
    solver.linear_solver_ordering = ordering;
  }
  // With bounds Ceres follows each step with a projected Armijo line search.
  // Its default cubic interpolation evaluates the Jacobian at the trial
  // step, which the search then accepts at once unless it fails Armijo's
  // test; a quadratic one needs the cost there only (the gradient at the
  // current point, which it has, makes the quadratic).
  solver.line_search_interpolation_type = ceres::QUADRATIC;
  solver.max_num_iterations = max_iterations;
  solver.num_threads = settings_.threads;
  solver.function_tolerance = settings_.function_tolerance;
  solver.gradient_tolerance = 1e-30;
  solver.parameter_tolerance = 1e-14;
  solver.logging_type = ceres::SILENT;
  if (callback) {
    // A callback may read the variables (start.cc stops at a bound).
    solver.update_state_every_iteration = true;
    solver.callbacks.push_back(callback);
  }
  ceres::Solver::Summary summary;
  ceres::Solve(solver, lights_.empty() ? &solve_problem_ : &problem_, &summary);
  return summary;
}

void SampleResiduals(const PixelSamples& s,
                     const Parameterization& parameterization,
                     const MaterialProblem::Settings& settings,
                     const double* variables,
                     const double* light,
                     std::vector<double>* out) {
  out->resize(3 * s.size());
  const size_t step = settings.pixels_per_block;
  const size_t blocks = (s.size() + step - 1) / step;
  const double* parameters[] = {variables, light};
  // Blocks in turn over the threads: each writes its own rows.
  auto evaluate = [&](size_t first, size_t stride) {
    for (size_t b = first; b < blocks; b += stride) {
      const size_t begin = b * step, end = std::min(s.size(), begin + step);
      const std::unique_ptr<ceres::CostFunction> cost(
          BlockCost(s, begin, end, parameterization, settings, light != nullptr));
      cost->Evaluate(parameters, out->data() + 3 * begin, nullptr);
    }
  };
  const size_t threads = std::min(blocks, size_t(std::max(1, settings.threads)));
  std::vector<std::thread> pool;
  for (size_t t = 1; t < threads; ++t) pool.emplace_back(evaluate, t, threads);
  evaluate(0, std::max<size_t>(1, threads));
  for (std::thread& t : pool) t.join();
}

}  // namespace ctfit::fit_internal
