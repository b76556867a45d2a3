#include "geometry_uncertainty.h"

#include <algorithm>
#include <cmath>

namespace ctfit::fit_internal {
namespace {

Eigen::Vector3d MovedNormal(double nx,
                            double ny,
                            const Circle& circle,
                            const Eigen::Vector3d& delta) {
  const double r = circle.radius_px;
  const double x = (nx * r - delta.x()) / (r + delta.z());
  const double y = (ny * r + delta.y()) / (r + delta.z());
  return {x, y, std::sqrt(std::max(0.0, 1.0 - x * x - y * y))};
}

// Two unit vectors spanning the plane orthogonal to unit `l`.
void TangentBasis(const Eigen::Vector3d& l, Eigen::Vector3d* t1, Eigen::Vector3d* t2) {
  const Eigen::Vector3d a =
      std::abs(l.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  *t1 = l.cross(a).normalized();
  *t2 = l.cross(*t1).normalized();
}

}  // namespace

PixelSamples MoveGeometry(const PixelSamples& s,
                          const Circle& circle,
                          const Eigen::Vector3d& delta,
                          const Eigen::Vector3d& light,
                          const Eigen::Vector3d& moved_light) {
  PixelSamples out = s;
  const Eigen::Vector3d h = (light + kViewDirection).normalized();
  const Eigen::Vector3d moved_h = (moved_light + kViewDirection).normalized();
  out.v_dot_h = moved_h.z();
  for (size_t i = 0; i < s.size(); ++i) {
    const Eigen::Vector3d n(s.nx[i], s.ny[i], s.nz[i]);
    const Eigen::Vector3d moved = MovedNormal(s.nx[i], s.ny[i], circle, delta);
    // Stored cosines may be a block's members' mean (large_selection.h):
    // move them by the change at the block's mean direction.
    const double length = s.mean_normal_length.empty() ? 1.0 : double(s.mean_normal_length[i]);
    out.nx[i] = moved.x();
    out.ny[i] = moved.y();
    out.nz[i] = moved.z();
    out.n_dot_l[i] = s.n_dot_l[i] + length * (moved.dot(moved_light) - n.dot(light));
    out.n_dot_h[i] = s.n_dot_h[i] + moved.dot(moved_h) - n.dot(h);
  }
  for (size_t j = 0; j < s.sub_nz.size(); ++j) {
    const Eigen::Vector3d moved = MovedNormal(s.sub_nx[j], s.sub_ny[j], circle, delta);
    out.sub_nx[j] = moved.x();
    out.sub_ny[j] = moved.y();
    out.sub_nz[j] = moved.z();
    out.sub_n_dot_l[j] = moved.dot(moved_light);
    out.sub_n_dot_h[j] = moved.dot(moved_h);
  }
  return out;
}

GeometryJacobian ComputeGeometryJacobian(const FitView& view,
                                         const double* variables,
                                         const std::vector<double*>& lights,
                                         std::vector<size_t>* owners) {
  const std::vector<PixelSamples>& samples = view.samples;
  const std::vector<Observation>& observations = view.observations;
  const GeometryPrior& prior = view.prior;
  const Parameterization& parameterization = view.parameterization;
  const MaterialProblem::Settings& settings = view.settings;
  // The geometry vector: three entries per distinct uncertain circle, then
  // two per given, uncertain light.
  std::vector<std::vector<int>> columns(samples.size());
  std::vector<int> circle_column(samples.size(), -1), light_column(samples.size(), -1);
  std::vector<Eigen::Matrix3d> circle_blocks;
  std::vector<size_t> circle_owner;
  int size = 0;
  for (size_t k = 0; k < samples.size(); ++k) {
    const size_t o = size_t(samples[k].observation);
    if (prior.circle_covariance[o].isZero(0.0)) continue;
    for (size_t c = 0; c < circle_owner.size(); ++c) {
      const Observation& a = observations[circle_owner[c]];
      const Observation& b = observations[o];
      if (SameCircle(a.sphere, b.sphere)) {
        circle_column[k] = 3 * int(c);
      }
    }
    if (circle_column[k] < 0) {
      circle_column[k] = 3 * int(circle_owner.size());
      circle_owner.push_back(o);
      circle_blocks.push_back(prior.circle_covariance[o]);
    }
  }
  size = 3 * int(circle_owner.size());
  const bool light_columns = !prior.lights_fitted && prior.light_sigma_rad > 0;
  if (light_columns) {
    for (size_t k = 0; k < samples.size(); ++k) {
      light_column[k] = size;
      size += 2;
    }
  }
  GeometryJacobian g;
  g.prior = Eigen::MatrixXd::Zero(size, size);
  g.estimated = 3 * int(circle_owner.size());
  g.offset = Eigen::VectorXd::Zero(g.estimated);
  for (size_t c = 0; c < circle_owner.size(); ++c) {
    if (circle_owner[c] < prior.circle_offset.size())
      g.offset.segment<3>(3 * c) = prior.circle_offset[circle_owner[c]];
  }
  if (owners) *owners = circle_owner;
  for (size_t c = 0; c < circle_blocks.size(); ++c)
    g.prior.block<3, 3>(3 * c, 3 * c) = circle_blocks[c];
  // An RMS angle sigma: sigma^2 / 2 along each tangent direction.
  const double per_axis = prior.light_sigma_rad * prior.light_sigma_rad / 2.0;
  for (size_t k = 0; k < samples.size() && light_columns; ++k) {
    g.prior.block<2, 2>(light_column[k], light_column[k]) = Eigen::Matrix2d::Identity() * per_axis;
  }

  // Forward differences (the residuals are smooth in the geometry over these
  // steps), each over one observation's samples alone (their
  // rows are that observation's rows of the fit: blocks start at its first
  // sample). Steps: small against a pixel and a highlight, large against
  // round-off.
  constexpr double kCircleStepPx = 0.01;
  constexpr double kLightStepRad = 1e-4;
  std::vector<double> x(variables, variables + parameterization.NumVariables());
  std::vector<Eigen::Vector3d> light_copies;
  for (double* l : lights) light_copies.emplace_back(l[0], l[1], l[2]);
  auto residuals = [&](PixelSamples moved) {
    // The problem's cost functions point into this vector: it must outlive them.
    const std::vector<PixelSamples> one = {std::move(moved)};
    std::vector<double> xv = x;
    std::vector<Eigen::Vector3d> lv = light_copies;
    std::vector<double*> pointers;
    for (Eigen::Vector3d& l : lv) pointers.push_back(l.data());
    MaterialProblem problem(one, parameterization, view.held, settings, xv.data(), pointers);
    return problem.Residuals(settings.threads);
  };
  for (size_t k = 0; k < samples.size(); ++k) {
    const PixelSamples& s = samples[k];
    const size_t o = size_t(s.observation);
    const Circle& circle = observations[o].sphere;
    const Eigen::Vector3d l = view.light_directions[o].normalized();
    const int rows = int(3 * s.size());
    std::vector<int> cols;
    std::vector<std::vector<double>> derivative;
    if (circle_column[k] < 0 && light_column[k] < 0) {
      g.per_observation.emplace_back(rows, 0);
      g.columns.emplace_back();
      continue;
    }
    const std::vector<double> at = residuals(s);
    if (circle_column[k] >= 0) {
      for (int a = 0; a < 3; ++a) {
        Eigen::Vector3d step = Eigen::Vector3d::Zero();
        step[a] = kCircleStepPx;
        const std::vector<double> plus = residuals(MoveGeometry(s, circle, step, l, l));
        std::vector<double> d(static_cast<size_t>(rows));
        for (int r = 0; r < rows; ++r)
          d[size_t(r)] = (plus[size_t(r)] - at[size_t(r)]) / kCircleStepPx;
        derivative.push_back(std::move(d));
        cols.push_back(circle_column[k] + a);
      }
    }
    if (light_column[k] >= 0) {
      Eigen::Vector3d t[2];
      TangentBasis(l, &t[0], &t[1]);
      for (int a = 0; a < 2; ++a) {
        const Eigen::Vector3d plus_l = (l + kLightStepRad * t[a]).normalized();
        const Eigen::Vector3d none = Eigen::Vector3d::Zero();
        const std::vector<double> plus = residuals(MoveGeometry(s, circle, none, l, plus_l));
        std::vector<double> d(static_cast<size_t>(rows));
        for (int r = 0; r < rows; ++r)
          d[size_t(r)] = (plus[size_t(r)] - at[size_t(r)]) / kLightStepRad;
        derivative.push_back(std::move(d));
        cols.push_back(light_column[k] + a);
      }
    }
    RowMajorMatrix m(rows, int(cols.size()));
    for (size_t c = 0; c < cols.size(); ++c)
      for (int r = 0; r < rows; ++r) m(r, int(c)) = derivative[c][size_t(r)];
    g.per_observation.push_back(std::move(m));
    g.columns.push_back(std::move(cols));
  }
  return g;
}

}  // namespace ctfit::fit_internal
