// Circle fits to edge points (circle_fit.h): algebraic, RANSAC consensus and
// the robust geometric fit with its covariance.
#include "ctfit/detect/circle_fit.h"

#include <ceres/ceres.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <random>

namespace ctfit {
namespace {

// Signed distance of a point from the circle (cx, cy, r), in pixels.
struct CircleDistanceResidual {
  CircleDistanceResidual(double x, double y) : x_(x), y_(y) {}
  template <typename T>
  bool operator()(const T* const circle, T* residual) const {
    using std::sqrt;
    const T dx = T(x_) - circle[0];
    const T dy = T(y_) - circle[1];
    // The radius is a free parameter (not r^2): the residual is then exactly
    // the geometric distance. The guard keeps the derivative finite at the centre.
    residual[0] = sqrt(dx * dx + dy * dy + T(1e-18)) - circle[2];
    return true;
  }
  static ceres::CostFunction* Create(double x, double y) {
    return new ceres::AutoDiffCostFunction<CircleDistanceResidual, 1, 3>(
        new CircleDistanceResidual(x, y));
  }
  double x_, y_;
};

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + mid, v.end());
  return v[mid];
}

void GeometricFit(const std::vector<Eigen::Vector2d>& points,
                  const std::vector<uint8_t>& use,
                  double huber_px,
                  double* circle) {
  ceres::Problem problem;
  for (size_t i = 0; i < points.size(); ++i) {
    if (!use[i]) continue;
    problem.AddResidualBlock(CircleDistanceResidual::Create(points[i].x(), points[i].y()),
                             new ceres::HuberLoss(huber_px),
                             circle);
  }
  problem.SetParameterLowerBound(circle, 2, 1e-3);
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = 50;
  options.logging_type = ceres::SILENT;
  options.function_tolerance = 1e-12;
  options.parameter_tolerance = 1e-12;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
}

}  // namespace

std::optional<Circle> FitCircleAlgebraic(const std::vector<Eigen::Vector2d>& points) {
  if (points.size() < 3) return std::nullopt;
  // Centre the data first for conditioning.
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : points) mean += p;
  mean /= double(points.size());
  Eigen::MatrixXd a(points.size(), 3);
  Eigen::VectorXd b(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector2d q = points[i] - mean;
    a.row(i) << q.x(), q.y(), 1.0;
    b(i) = -(q.squaredNorm());
  }
  const Eigen::Vector3d s = a.colPivHouseholderQr().solve(b);
  const Eigen::Vector2d c = -0.5 * s.head<2>();
  const double r2 = c.squaredNorm() - s(2);
  if (!std::isfinite(r2) || r2 <= 0) return std::nullopt;
  return Circle{c.x() + mean.x(), c.y() + mean.y(), std::sqrt(r2)};
}

// The circle through three points, if they are not collinear.
std::optional<Circle> CircleThrough(const Eigen::Vector2d& a,
                                    const Eigen::Vector2d& b,
                                    const Eigen::Vector2d& c) {
  const double d =
      2 * (a.x() * (b.y() - c.y()) + b.x() * (c.y() - a.y()) + c.x() * (a.y() - b.y()));
  if (std::abs(d) < 1e-9) return std::nullopt;
  const double a2 = a.squaredNorm(), b2 = b.squaredNorm(), c2 = c.squaredNorm();
  const double x = (a2 * (b.y() - c.y()) + b2 * (c.y() - a.y()) + c2 * (a.y() - b.y())) / d;
  const double y = (a2 * (c.x() - b.x()) + b2 * (a.x() - c.x()) + c2 * (b.x() - a.x())) / d;
  return Circle{x, y, std::hypot(a.x() - x, a.y() - y)};
}

// RANSAC (Fischler and Bolles 1981): the circle through three points that
// most others lie on. Where a large share of the points is not on the
// circle at all (a sphere's terminator, seen on rays over its unlit side
// against an equally dark backdrop), a robust loss started from a
// compromise circle cannot separate the two sets; consensus can.
std::vector<uint8_t> ConsensusSet(const std::vector<Eigen::Vector2d>& points, double tolerance_px) {
  std::mt19937 rng(12345);  // fixed: detection must be deterministic
  std::uniform_int_distribution<size_t> pick(0, points.size() - 1);
  std::vector<uint8_t> best(points.size(), 1);
  size_t best_count = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const auto c = CircleThrough(points[pick(rng)], points[pick(rng)], points[pick(rng)]);
    if (!c || !(c->radius_px > 2)) continue;
    size_t count = 0;
    for (const auto& p : points)
      count +=
          std::abs(std::hypot(p.x() - c->cx_px, p.y() - c->cy_px) - c->radius_px) <= tolerance_px;
    if (count > best_count) {
      best_count = count;
      for (size_t i = 0; i < points.size(); ++i) {
        best[i] = std::abs(std::hypot(points[i].x() - c->cx_px, points[i].y() - c->cy_px) -
                           c->radius_px) <= tolerance_px;
      }
    }
  }
  return best;
}

std::optional<CircleFit> FitCircleRobust(const std::vector<Eigen::Vector2d>& points,
                                         std::optional<Circle> initial,
                                         bool consensus) {
  if (!initial) initial = FitCircleAlgebraic(points);
  if (!initial || points.size() < 3) return std::nullopt;
  double circle[3] = {initial->cx_px, initial->cy_px, initial->radius_px};
  // Start from the consensus set of a RANSAC search, then let the geometric
  // fit's outlier rounds settle which points belong.
  std::vector<uint8_t> use = consensus
                                 ? ConsensusSet(points, std::max(0.75, 0.01 * initial->radius_px))
                                 : std::vector<uint8_t>(points.size(), 1);
  if (consensus && std::count(use.begin(), use.end(), 1) >= 3) {
    std::vector<Eigen::Vector2d> consensus;
    for (size_t i = 0; i < points.size(); ++i)
      if (use[i]) consensus.push_back(points[i]);
    if (auto a = FitCircleAlgebraic(consensus)) {
      circle[0] = a->cx_px;
      circle[1] = a->cy_px;
      circle[2] = a->radius_px;
    }
  } else {
    use.assign(points.size(), 1);
  }
  std::vector<double> distance(points.size());
  auto measure = [&] {
    for (size_t i = 0; i < points.size(); ++i) {
      distance[i] =
          std::abs(std::hypot(points[i].x() - circle[0], points[i].y() - circle[1]) - circle[2]);
    }
  };
  for (int round = 0; round < 4; ++round) {
    GeometricFit(points, use, 0.5, circle);
    measure();
    std::vector<double> used;
    for (size_t i = 0; i < points.size(); ++i)
      if (use[i]) used.push_back(distance[i]);
    // 1.4826 MAD estimates sigma for Gaussian scatter; the floor keeps a
    // near-perfect fit from discarding good points over round-off.
    const double limit = std::max(3.0 * 1.4826 * Median(used), 0.3);
    bool changed = false;
    for (size_t i = 0; i < points.size(); ++i) {
      const uint8_t keep = distance[i] <= limit ? 1 : 0;
      changed = changed || keep != use[i];
      use[i] = keep;
    }
    if (!changed) break;
    if (round == 3) {
      GeometricFit(points, use, 0.5, circle);
      measure();
    }
  }
  CircleFit fit;
  fit.circle = {circle[0], circle[1], circle[2]};
  fit.inlier = use;
  double sum2 = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    if (!use[i]) continue;
    ++fit.inliers;
    sum2 += distance[i] * distance[i];
  }
  if (fit.inliers < 3 || !std::isfinite(circle[0]) || !std::isfinite(circle[2]))
    return std::nullopt;
  fit.residual_px = std::sqrt(sum2 / fit.inliers);
  Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < points.size(); ++i) {
    if (!use[i]) continue;
    const Eigen::Vector2d d = points[i] - Eigen::Vector2d(circle[0], circle[1]);
    const double len = d.norm();
    if (!(len > 0)) continue;
    const Eigen::Vector3d a(-d.x() / len, -d.y() / len, -1.0);
    ata += a * a.transpose();
  }
  // Residuals over inliers - 3 fitted values; points on a near-perfect
  // circle (a render) still scatter by sub-pixel sampling, never 0 here.
  const double dof = std::max(1, fit.inliers - 3);
  const Eigen::FullPivLU<Eigen::Matrix3d> lu(ata);
  if (lu.isInvertible()) fit.covariance = lu.inverse() * (sum2 / dof);
  return fit;
}

}  // namespace ctfit
