#pragma once
// Fitting a circle to edge points.
//
// Algebraic first (Kasa 1976: least squares on x^2 + y^2 + D x + E y + F = 0,
// linear, no start needed), then geometric: minimise sum rho(|p_i - c| - r)
// by Levenberg-Marquardt with a Huber loss, drop points whose distance residual exceeds
// max(3 sigma_MAD, 0.3 px) and refit. The geometric residual is the distance
// in pixels, so the fit is unbiased for arcs (the algebraic one is not).

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "ctfit/geometry/sphere.h"

namespace ctfit {

struct CircleFit {
  Circle circle;
  std::vector<uint8_t> inlier;  // per input point
  int inliers = 0;
  double residual_px = 0.0;  // RMS distance of inliers to the circle
  // Covariance of (cx, cy, r), px^2, from the inliers' scatter:
  // residual_px^2 (A^T A)^-1 with A's rows the distance's derivatives
  // (-(p - c)/|p - c|, -1). A partial arc gives the right, larger, spread
  // along the direction it does not cover.
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
};

// Nothing if fewer than 3 points or they are collinear.
std::optional<Circle> FitCircleAlgebraic(const std::vector<Eigen::Vector2d>& points);

// Robust geometric fit from `initial` (or the algebraic fit if none). With
// `consensus`, a RANSAC search (300 three-point circles) picks the starting
// point set first: needed when many points lie off the circle, not once the
// points come from a search around a good circle.
std::optional<CircleFit> FitCircleRobust(const std::vector<Eigen::Vector2d>& points,
                                         std::optional<Circle> initial = std::nullopt,
                                         bool consensus = true);

}  // namespace ctfit
