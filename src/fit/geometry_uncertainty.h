#pragma once
// How the pixels' residuals move with the geometry a fit holds at given
// values: the sphere's circle (cx, cy, r) and given light directions. With
// their prior covariance this is the GeometryJacobian that
// ComputeVariableCovariance turns into the parameters' geometric uncertainty.
//
// The derivatives are forward differences of the residuals at the fitted
// variables, with every sample's normal (and footprint sub-sample normals)
// moved as the circle moves: at a fixed image point (x, y),
//   n_x = (x - cx)/r,  n_y = -(y - cy)/r   (geometry/sphere.h),
// so n_x' = (n_x r - dcx)/(r + dr), n_y' = (n_y r + dcy)/(r + dr), and n_z
// follows from |n| = 1. A light moves in its tangent plane; n.l, n.h and v.h
// follow. Nothing is selected again, so the rows stay those of the fit.

#include <Eigen/Core>
#include <vector>

#include "ctfit/fit/covariance.h"
#include "ctfit/fit/observation.h"
#include "ctfit/fit/pixel_samples.h"
#include "material_problem.h"

namespace ctfit::fit_internal {

// `samples` with the circle moved by (dcx, dcy, dr) px and the light
// changed from `light` to `moved_light` (unit vectors): *moved, a copy of
// `samples`, gets the moved normals, cosines and v.h (its other fields stay).
void MoveGeometry(const PixelSamples& samples,
                  const Circle& circle,
                  const Eigen::Vector3d& delta,
                  const Eigen::Vector3d& light,
                  const Eigen::Vector3d& moved_light,
                  PixelSamples* moved);

struct GeometryPrior {
  // Per observation: its circle's covariance (px^2; zero: exact) and whether
  // its light is given (not fitted) with an uncertainty.
  std::vector<Eigen::Matrix3d> circle_covariance;
  // How far each observation's circle now lies from the one measured (the
  // detection or mask), px: the circles are estimated with the material.
  std::vector<Eigen::Vector3d> circle_offset;
  double light_sigma_rad = 0.0;  // RMS angle of a given light's error; 0: exact
  bool lights_fitted = false;
};

// Buffers of the geometry Jacobian's differences (a moved copy of the
// samples, residual vectors), kept by a fit between its calls: reused
// storage is not faulted in again.
struct GeometryScratch {
  PixelSamples moved;
  std::vector<double> at, plus;
};

// The pixels of a fit and how its problem is posed: what the geometry
// Jacobian and the eta decision both read.
struct FitView {
  const std::vector<PixelSamples>& samples;
  const std::vector<Observation>& observations;
  const std::vector<Eigen::Vector3d>& light_directions;  // per observation, fitted or given
  const GeometryPrior& prior;
  const Parameterization& parameterization;
  const std::vector<int>& held;
  const MaterialProblem::Settings& settings;
  GeometryScratch* scratch = nullptr;  // optional
};

// The residuals' derivatives over observation k's rows, for each observation.
// Observations that share one circle (the same values) share its three
// columns, which come first (GeometryJacobian::estimated); `circle_owner`
// receives, per circle, the first observation that has it. The caller sets
// the residual variance. `variables` and `lights` are the fitted values (lights: empty
// unless fitted; `light_directions` the directions either way). `at`, where
// given, holds each sample set's residuals at `variables` (SampleResiduals),
// which the differences then take instead of evaluating them again.
GeometryJacobian ComputeGeometryJacobian(const FitView& view,
                                         const double* variables,
                                         const std::vector<double*>& lights,
                                         std::vector<size_t>* circle_owner = nullptr,
                                         const std::vector<std::vector<double>>* at = nullptr);

}  // namespace ctfit::fit_internal
