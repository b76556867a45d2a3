// Circle fits to edge points (circle_fit.h): algebraic, RANSAC consensus and
// the robust geometric fit with its covariance.
#include "ctfit/detect/circle_fit.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <random>

namespace ctfit {
namespace {

// The geometric fit's objective, sum_i rho(d_i^2) with d_i = |p_i - c| - r
// the signed distance in pixels and rho Huber's loss at scale delta (as
// Ceres's HuberLoss: rho(s) = s for s <= delta^2, 2 delta sqrt(s) - delta^2
// beyond), and its IRLS normal equations: weights w_i = rho'(d_i^2) (1, or
// delta / |d_i| beyond delta) make J^T W d half the objective's gradient, so
// a step that solves them moves toward the same minimum a general solver
// finds. The radius is a free parameter (not r^2): d_i is then exactly the
// geometric distance.
struct HuberCircleCost {
  double cost = 0.0;
  Eigen::Matrix3d jtj = Eigen::Matrix3d::Zero();
  Eigen::Vector3d jtd = Eigen::Vector3d::Zero();
};

HuberCircleCost EvaluateHuberCircle(const std::vector<Eigen::Vector2d>& points,
                                    const std::vector<uint8_t>& use,
                                    double delta,
                                    const Eigen::Vector3d& circle,
                                    bool with_jacobian) {
  HuberCircleCost out;
  for (size_t i = 0; i < points.size(); ++i) {
    if (!use[i]) continue;
    const double dx = points[i].x() - circle[0], dy = points[i].y() - circle[1];
    // The guard keeps the derivative finite at the centre.
    const double len = std::sqrt(dx * dx + dy * dy + 1e-18);
    const double d = len - circle[2];
    const double ad = std::abs(d);
    out.cost += ad <= delta ? d * d : 2 * delta * ad - delta * delta;
    if (!with_jacobian) continue;
    const double w = ad <= delta ? 1.0 : delta / ad;
    const Eigen::Vector3d j(-dx / len, -dy / len, -1.0);
    out.jtj.noalias() += w * j * j.transpose();
    out.jtd += w * d * j;
  }
  return out;
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + mid, v.end());
  return v[mid];
}

// Levenberg-Marquardt on the Huber objective (HuberCircleCost), radius kept
// >= 1e-3 px; stops when a step changes the cost or the circle by less than
// 1e-12 relative, or after 50 iterations. Written out rather than handed to
// Ceres: three parameters and a few hundred points, where building a
// problem of one residual block per point cost more than solving it.
void GeometricFit(const std::vector<Eigen::Vector2d>& points,
                  const std::vector<uint8_t>& use,
                  double huber_px,
                  double* circle_out) {
  Eigen::Vector3d circle(circle_out[0], circle_out[1], circle_out[2]);
  HuberCircleCost current = EvaluateHuberCircle(points, use, huber_px, circle, true);
  double lambda = 1e-4;
  for (int iteration = 0; iteration < 50 && lambda < 1e16; ++iteration) {
    Eigen::Matrix3d damped = current.jtj;
    damped.diagonal() += lambda * current.jtj.diagonal().cwiseMax(1e-12);
    const Eigen::Vector3d step = damped.ldlt().solve(-current.jtd);
    if (!step.allFinite()) break;
    Eigen::Vector3d next = circle + step;
    next[2] = std::max(next[2], 1e-3);
    const HuberCircleCost trial = EvaluateHuberCircle(points, use, huber_px, next, false);
    if (!(trial.cost < current.cost)) {
      lambda *= 4;
      continue;
    }
    const double decrease = current.cost - trial.cost;
    const double moved = (next - circle).norm();
    circle = next;
    lambda = std::max(1e-12, lambda / 3);
    if (decrease <= 1e-12 * current.cost || moved <= 1e-12 * (circle.norm() + 1e-12)) break;
    current = EvaluateHuberCircle(points, use, huber_px, circle, true);
  }
  for (int k = 0; k < 3; ++k) circle_out[k] = circle[k];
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
    // Distances by sqrt, not std::hypot: pixel coordinates cannot overflow,
    // and hypot's care costs a large share of the search.
    const Eigen::Vector2d centre(c->cx_px, c->cy_px);
    size_t count = 0;
    for (const auto& p : points)
      count += std::abs((p - centre).norm() - c->radius_px) <= tolerance_px;
    if (count > best_count) {
      best_count = count;
      for (size_t i = 0; i < points.size(); ++i) {
        best[i] = std::abs((points[i] - centre).norm() - c->radius_px) <= tolerance_px;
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
          std::abs((points[i] - Eigen::Vector2d(circle[0], circle[1])).norm() - circle[2]);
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
