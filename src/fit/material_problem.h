#pragma once
// The least-squares problem of a fit: one residual block per run of pixels of
// one observation, over the optimiser's material variables (and, with fitted
// lights, one unit 3-vector per observation on the sphere manifold), within
// the parameterization's bounds, with some slots held.

#include <ceres/ceres.h>

#include <vector>

#include "ctfit/fit/parameterization.h"
#include "ctfit/fit/pixel_samples.h"
#include "ctfit/fit/robust_loss.h"

namespace ctfit::fit_internal {

// The least-squares problem over a set of pixels, in the optimiser's variables.
class MaterialProblem {
 public:
  struct Settings {
    FresnelAngle angle;
    size_t pixels_per_block;
    int threads;
    RobustLoss loss;
    // Ceres' relative cost decrease that ends the solve. Tight by default:
    // noiseless round trips must recover parameters to 1e-4, and an
    // iteration is cheap next to a second fit.
    double function_tolerance = 1e-10;
  };

  // lights: empty, or one unit 3-vector per observation, fitted on the
  // sphere. `fixed` may name the tied ks_g, ks_b slots of scalar ks: they are
  // not in the problem's material block (its first NumVariables() slots).
  MaterialProblem(const std::vector<PixelSamples>& samples,
                  const Parameterization& parameterization,
                  const std::vector<int>& fixed,
                  const Settings& settings,
                  double* variables,
                  const std::vector<double*>& lights = {});

  ceres::Solver::Summary Solve(int max_iterations, ceres::IterationCallback* callback);

  ceres::Problem& problem() { return problem_; }

 private:
  // The variables' bounds and held slots, in `problem`.
  void Bound(const Parameterization& parameterization,
             const std::vector<int>& fixed,
             ceres::Problem* problem);

  Settings settings_;
  double* variables_;
  std::vector<double*> lights_;
  // problem_ owns the blocks' cost functions; with given lights the solver
  // sees them through solve_problem_'s GramRootCosts (declared after it, so
  // destroyed first).
  ceres::Problem problem_;
  ceres::Problem solve_problem_;
};

// The residuals of one observation's samples `s` at `variables` (and at
// `light`, a unit 3-vector, where lights are fitted; else null): the rows
// MaterialProblem poses for them, in its order, evaluated block by block
// without building a problem. Into *out, whose storage is reused.
void SampleResiduals(const PixelSamples& s,
                     const Parameterization& parameterization,
                     const MaterialProblem::Settings& settings,
                     const double* variables,
                     const double* light,
                     std::vector<double>* out);

}  // namespace ctfit::fit_internal
