#pragma once
// The Gauss-Newton covariance of the optimiser's variables at a least-squares
// optimum: C = (J^T J)^-1 over the free variables (zero rows and columns for
// held ones), for unit residual variance; the caller scales it by the
// residual variance and maps it to the material parameters.
//
// Why not ceres::Covariance: in Ceres 2.1 its DENSE_SVD algorithm takes a
// dense SVD of the whole (3 x pixels) x 9 Jacobian, costly next to the fit
// itself (bench/), while J^T J is 9 x 9 and holds the same information. J comes from the problem's
// own autodiff cost functions.
//
// Fitted light directions (--fit-light) are further parameter blocks on the
// unit sphere. They enter J^T J in their 2-dimensional tangent space (the
// manifold's PlusJacobian), so the material's covariance is the marginal one,
// with the lights' uncertainty accounted for.

#include <ceres/ceres.h>

#include <Eigen/Core>
#include <vector>

#include "ctfit/material/material.h"

namespace ctfit {

using MaterialMatrix = Eigen::Matrix<double, kNumMaterialParameters, kNumMaterialParameters>;

using RowMajorMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Residual derivatives with respect to geometry whose values are themselves
// uncertain: the sphere's circle (from detection or a mask) and given light
// directions. Per observation, a matrix over that observation's residual rows
// (in the problem's order) whose columns are the entries `columns[k]` of one
// geometry vector g; `prior` is g's covariance.
//
// The first `estimated` entries (the circles) are estimated with the material:
// their prior is a measurement (the detection), and the pixels, whose normals
// they set, measure them too; `offset` is how far their current values lie
// from that measurement, and `residual_variance` weighs the pixels against
// it. The other entries (given lights) are only propagated.
struct GeometryJacobian {
  std::vector<RowMajorMatrix> per_observation;
  std::vector<std::vector<int>> columns;
  Eigen::MatrixXd prior;
  int estimated = 0;
  Eigen::VectorXd offset;
  double residual_variance = 0.0;
  int size() const { return int(prior.rows()); }
};

struct VariableCovariance {
  bool ok = false;  // false if J^T J is (nearly) singular on the free variables
  MaterialMatrix covariance = MaterialMatrix::Zero();
  double reciprocal_condition = 0;  // of the free block of J^T J, after Jacobi scaling
  // Per light block, its covariance in the tangent plane, radians^2.
  std::vector<Eigen::Matrix2d> light_covariance;
  // With a GeometryJacobian, `covariance` is the marginal one of the joint
  // estimate of the variables and the estimated geometry, Gauss-Newton
  // information J^T J with [J G_e] and the prior's s^2 C_e^-1; noise_only is
  // (J^T J)^-1 as without geometry. geometry_covariance is what the
  // propagated entries add, absolute (not scaled by s^2): the fit holds them
  // at their given values, so the estimate moves by dz = -H^-1 B dg with
  // covariance A C_g A^T, A = H^-1 B.
  MaterialMatrix noise_only = MaterialMatrix::Zero();
  MaterialMatrix geometry_covariance = MaterialMatrix::Zero();
  std::vector<Eigen::Matrix2d> light_geometry_covariance;
  // The Gauss-Newton step of the estimated geometry entries toward the joint
  // optimum (with their prior), px: zero when already there.
  Eigen::VectorXd geometry_step;
  // Their marginal covariance, px^2 (absolute).
  Eigen::MatrixXd geometry_estimate_covariance;
};

// The gradient of the cost 1/2 sum r^2 with respect to the material
// variables (held ones included), J^T r, from the problem's cost functions;
// and, if asked, the diagonal of J^T J (the Gauss-Newton curvature).
Eigen::Matrix<double, kNumMaterialParameters, 1> CostGradient(
    ceres::Problem& problem,
    const double* variables,
    int threads,
    Eigen::Matrix<double, kNumMaterialParameters, 1>* curvature = nullptr);

// held_priors: held variables (index, variance) that stand at a prior
// rather than a known value; what their spread does to the free variables is
// propagated like the given lights' (into geometry_covariance).
// `problem`'s parameter blocks are `variables` and the 3-vectors `lights`
// (each with a manifold). Evaluates every residual block's Jacobian once, on
// `threads` threads.
VariableCovariance ComputeVariableCovariance(
    ceres::Problem& problem,
    const double* variables,
    const std::vector<int>& fixed,
    int threads,
    const std::vector<double*>& lights = {},
    const GeometryJacobian* geometry = nullptr,
    const std::vector<std::pair<int, double>>& held_priors = {});

}  // namespace ctfit
