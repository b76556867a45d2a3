#pragma once
// The Gauss-Newton covariance of the optimiser's variables at a least-squares
// optimum: C = (J^T J)^-1 over the free variables (zero rows and columns for
// held ones), for unit residual variance; the caller scales it by the
// residual variance and maps it to the material parameters.
//
// Why not ceres::Covariance: in Ceres 2.1 its DENSE_SVD algorithm takes a
// dense SVD of the whole (3 x pixels) x 9 Jacobian, which took 0.63 s of a
// 1.1 s fit of a 512^2 image (SPARSE_QR: 1.4 s); J^T J is 9 x 9 and holds the
// same information. J comes from the problem's own autodiff cost functions.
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

struct VariableCovariance {
  bool ok = false;                  // false if J^T J is (nearly) singular on the free variables
  MaterialMatrix covariance = MaterialMatrix::Zero();
  double reciprocal_condition = 0;  // of the free block of J^T J, after Jacobi scaling
  // Per light block, its covariance in the tangent plane, radians^2.
  std::vector<Eigen::Matrix2d> light_covariance;
};

// The gradient of the cost 1/2 sum r^2 with respect to the material
// variables (held ones included), J^T r, from the problem's cost functions;
// and, if asked, the diagonal of J^T J (the Gauss-Newton curvature).
Eigen::Matrix<double, kNumMaterialParameters, 1> CostGradient(
    ceres::Problem& problem, const double* variables, int threads,
    Eigen::Matrix<double, kNumMaterialParameters, 1>* curvature = nullptr);

// `problem`'s parameter blocks are `variables` and the 3-vectors `lights`
// (each with a manifold). Evaluates every residual block's Jacobian once, on
// `threads` threads.
VariableCovariance ComputeVariableCovariance(ceres::Problem& problem,
                                             const double* variables,
                                             const std::vector<int>& fixed,
                                             int threads,
                                             const std::vector<double*>& lights = {});

}  // namespace ctfit
