// How the residuals move with the circle and the given lights: the geometry
// Jacobian by forward differences over moved normals (geometry_uncertainty.h).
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

void MoveGeometry(const PixelSamples& s,
                  const Circle& circle,
                  const Eigen::Vector3d& delta,
                  const Eigen::Vector3d& light,
                  const Eigen::Vector3d& moved_light,
                  PixelSamples* moved_samples) {
  PixelSamples& out = *moved_samples;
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
}

namespace {

// Where each observation's geometry enters the geometry vector: three
// entries per distinct uncertain circle, then two per given, uncertain light.
struct GeometryColumns {
  std::vector<int> circle_column, light_column;  // per sample set; -1: none
  std::vector<size_t> circle_owner;              // per circle, its first observation
  std::vector<Eigen::Matrix3d> circle_blocks;    // per circle, its covariance
  int size = 0;
};

GeometryColumns AssignColumns(const FitView& view) {
  const std::vector<PixelSamples>& samples = view.samples;
  const GeometryPrior& prior = view.prior;
  GeometryColumns g;
  g.circle_column.assign(samples.size(), -1);
  g.light_column.assign(samples.size(), -1);
  for (size_t k = 0; k < samples.size(); ++k) {
    const size_t o = size_t(samples[k].observation);
    if (prior.circle_covariance[o].isZero(0.0)) continue;
    for (size_t c = 0; c < g.circle_owner.size(); ++c) {
      if (SameCircle(view.observations[g.circle_owner[c]].sphere, view.observations[o].sphere)) {
        g.circle_column[k] = 3 * int(c);
      }
    }
    if (g.circle_column[k] < 0) {
      g.circle_column[k] = 3 * int(g.circle_owner.size());
      g.circle_owner.push_back(o);
      g.circle_blocks.push_back(prior.circle_covariance[o]);
    }
  }
  g.size = 3 * int(g.circle_owner.size());
  if (!prior.lights_fitted && prior.light_sigma_rad > 0) {
    for (size_t k = 0; k < samples.size(); ++k) {
      g.light_column[k] = g.size;
      g.size += 2;
    }
  }
  return g;
}

// The geometry's prior covariance and the estimated circles' offsets.
void SetPrior(const GeometryColumns& columns, const GeometryPrior& prior, GeometryJacobian* g) {
  g->prior = Eigen::MatrixXd::Zero(columns.size, columns.size);
  g->estimated = 3 * int(columns.circle_owner.size());
  g->offset = Eigen::VectorXd::Zero(g->estimated);
  for (size_t c = 0; c < columns.circle_owner.size(); ++c) {
    if (columns.circle_owner[c] < prior.circle_offset.size())
      g->offset.segment<3>(3 * c) = prior.circle_offset[columns.circle_owner[c]];
  }
  for (size_t c = 0; c < columns.circle_blocks.size(); ++c)
    g->prior.block<3, 3>(3 * c, 3 * c) = columns.circle_blocks[c];
  // An RMS angle sigma: sigma^2 / 2 along each tangent direction.
  const double per_axis = prior.light_sigma_rad * prior.light_sigma_rad / 2.0;
  for (int column : columns.light_column) {
    if (column >= 0) g->prior.block<2, 2>(column, column) = Eigen::Matrix2d::Identity() * per_axis;
  }
}

}  // namespace

GeometryJacobian ComputeGeometryJacobian(const FitView& view,
                                         const double* variables,
                                         const std::vector<double*>& lights,
                                         std::vector<size_t>* owners,
                                         const std::vector<std::vector<double>>* at) {
  const GeometryColumns columns = AssignColumns(view);
  GeometryJacobian g;
  SetPrior(columns, view.prior, &g);
  if (owners) *owners = columns.circle_owner;
  // Forward differences (the residuals are smooth in the geometry over these
  // steps), each over one observation's samples alone (their rows are that
  // observation's rows of the fit: blocks start at its first sample). Steps:
  // small against a pixel and a highlight, large against round-off.
  constexpr double kCircleStepPx = 0.01;
  constexpr double kLightStepRad = 1e-4;
  std::vector<double> x(variables, variables + view.parameterization.NumVariables());
  std::vector<Eigen::Vector3d> light_copies;
  for (double* l : lights) light_copies.emplace_back(l[0], l[1], l[2]);
  // The moved copy and the residual vectors: the caller's scratch where it
  // gives one, so that their storage is reused from one call to the next.
  GeometryScratch local;
  GeometryScratch& scratch = view.scratch ? *view.scratch : local;
  auto residuals = [&](const PixelSamples& samples, std::vector<double>* out) {
    const double* light =
        light_copies.empty() ? nullptr : light_copies.at(size_t(samples.observation)).data();
    SampleResiduals(samples, view.parameterization, view.settings, x.data(), light, out);
  };
  for (size_t k = 0; k < view.samples.size(); ++k) {
    const PixelSamples& s = view.samples[k];
    const size_t o = size_t(s.observation);
    const Circle& circle = view.observations[o].sphere;
    const Eigen::Vector3d l = view.light_directions[o].normalized();
    const int rows = int(3 * s.size());
    std::vector<int> cols;
    for (int a = 0; a < 3 && columns.circle_column[k] >= 0; ++a)
      cols.push_back(columns.circle_column[k] + a);
    for (int a = 0; a < 2 && columns.light_column[k] >= 0; ++a)
      cols.push_back(columns.light_column[k] + a);
    RowMajorMatrix m(rows, int(cols.size()));
    const std::vector<double>& at_k = at ? (*at)[k] : scratch.at;
    if (!cols.empty()) {
      if (!at) residuals(s, &scratch.at);
      scratch.moved = s;  // MoveGeometry replaces its normals and cosines only
    }
    // Column c: (the moved samples' residuals - the residuals) / step.
    auto difference = [&](int c, double step) {
      residuals(scratch.moved, &scratch.plus);
      for (int r = 0; r < rows; ++r) m(r, c) = (scratch.plus[size_t(r)] - at_k[size_t(r)]) / step;
    };
    int c = 0;
    for (int a = 0; a < 3 && columns.circle_column[k] >= 0; ++a) {
      Eigen::Vector3d step = Eigen::Vector3d::Zero();
      step[a] = kCircleStepPx;
      MoveGeometry(s, circle, step, l, l, &scratch.moved);
      difference(c++, kCircleStepPx);
    }
    Eigen::Vector3d t[2];
    if (columns.light_column[k] >= 0) TangentBasis(l, &t[0], &t[1]);
    for (int a = 0; a < 2 && columns.light_column[k] >= 0; ++a) {
      const Eigen::Vector3d plus_l = (l + kLightStepRad * t[a]).normalized();
      MoveGeometry(s, circle, Eigen::Vector3d::Zero(), l, plus_l, &scratch.moved);
      difference(c++, kLightStepRad);
    }
    g.per_observation.push_back(std::move(m));
    g.columns.push_back(std::move(cols));
  }
  return g;
}

}  // namespace ctfit::fit_internal
