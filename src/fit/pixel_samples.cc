#include "ctfit/fit/pixel_samples.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "ctfit/brdf/cook_torrance.h"
#include "ctfit/material/material.h"

namespace ctfit {

void Observation::Check() const {
  if (!image || image->width <= 0 || image->height <= 0) {
    throw std::invalid_argument(label + ": no image");
  }
  try {
    sphere.Check();
    NormalizedDirection(light, "light");
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(label + ": " + e.what());
  }
  if (!intensity.allFinite() || (intensity.array() <= 0).any()) {
    throw std::invalid_argument(label + ": light intensity must be finite and > 0");
  }
}

PixelSamples SelectPixels(const Observation& observation,
                          int observation_index,
                          const PixelSelection& selection) {
  observation.Check();
  const Image& image = *observation.image;
  const Circle& circle = observation.sphere;
  const Eigen::Vector3d l = NormalizedDirection(observation.light, "light");
  PixelSamples out;
  out.observation = observation_index;
  const ShadingCosines<double> at_centre =
      ComputeShadingCosines<double>(kViewDirection, l, kViewDirection);
  out.v_dot_h = at_centre.v_dot_h;
  const Eigen::Vector3d h = (l + kViewDirection).normalized();

  const double reach = circle.radius_px * selection.rim_fraction;
  const int row0 = std::max(0, int(std::floor(circle.cy_px - reach)));
  const int row1 = std::min(image.height - 1, int(std::ceil(circle.cy_px + reach)));
  const int col0 = std::max(0, int(std::floor(circle.cx_px - reach)));
  const int col1 = std::min(image.width - 1, int(std::ceil(circle.cx_px + reach)));
  for (int row = row0; row <= row1; ++row) {
    for (int col = col0; col <= col1; ++col) {
      const Eigen::Vector2d p = PixelCenter(col, row);
      if (!(NormalizedRadius(circle, p.x(), p.y()) < selection.rim_fraction) ||
          !PixelInsideCircle(circle, col, row) || (image.IsSaturated(col, row) && !selection.censor_saturated)) {
        continue;
      }
      const float* px = image.At(col, row);
      if (!std::isfinite(px[0]) || !std::isfinite(px[1]) || !std::isfinite(px[2])) continue;
      const auto n = SphereNormalAt(circle, p.x(), p.y());
      if (!n) continue;
      out.col.push_back(col);
      out.row.push_back(row);
      out.nx.push_back(n->x());
      out.ny.push_back(n->y());
      out.nz.push_back(n->z());
      out.n_dot_l.push_back(n->dot(l));
      out.n_dot_h.push_back(n->dot(h));
      for (int c = 0; c < 3; ++c) out.value.push_back(px[c] / observation.intensity[c]);
      out.censored.push_back(image.IsSaturated(col, row) ? 1 : 0);
    }
  }
  return out;
}

size_t AddPixelFootprints(const Observation& observation,
                          const Material& material,
                          const PixelSelection& selection,
                          PixelSamples* s) {
  const int k = selection.footprint_samples;
  s->footprint_begin.assign(s->size() + 1, 0);
  s->sub_n_dot_l.clear();
  s->sub_n_dot_h.clear();
  s->sub_nx.clear();
  s->sub_ny.clear();
  s->sub_nz.clear();
  if (k <= 1) {
    s->footprint_begin.clear();
    return 0;
  }
  const Circle& circle = observation.sphere;
  const Eigen::Vector3d l = NormalizedDirection(observation.light, "light");
  const Eigen::Vector3d h = (l + kViewDirection).normalized();
  const Eigen::Vector3d ones = Eigen::Vector3d::Ones();
  size_t integrated = 0;
  std::vector<Eigen::Vector3d> normals(size_t(k) * k);
  for (size_t i = 0; i < s->size(); ++i) {
    s->footprint_begin[i] = uint32_t(s->sub_nz.size());
    // The angle a pixel spans on the sphere, about 1/(r n_z); the centre
    // sample's error is second order in it, relative to the highlight's width
    // m (specular) or to 1 (diffuse, which curves fast only at the rim).
    const double span = 1.0 / (circle.radius_px * std::max(s->nz[i], 0.05));
    const double off_highlight = std::acos(std::clamp(s->n_dot_h[i], -1.0, 1.0));
    const bool near_highlight = off_highlight < 6 * material.m + 4 * span && span > 0.02 * material.m;
    if (!near_highlight && span < 0.01) continue;
    bool all_inside = true;
    for (int sy = 0; sy < k; ++sy) {
      for (int sx = 0; sx < k; ++sx) {
        const auto n = SphereNormalAt(circle, s->col[i] + (sx + 0.5) / k, s->row[i] + (sy + 0.5) / k);
        all_inside = all_inside && n.has_value();
        if (n) normals[size_t(sy) * k + sx] = *n;
      }
    }
    if (!all_inside) continue;
    const Eigen::Vector3d centre(s->nx[i], s->ny[i], s->nz[i]);
    const double at_centre = ShadeMaterial(material, centre, l, ones).sum();
    double mean = 0.0;
    for (const Eigen::Vector3d& n : normals) mean += ShadeMaterial(material, n, l, ones).sum();
    mean /= double(normals.size());
    if (std::abs(mean - at_centre) <= selection.footprint_tolerance * std::max(std::abs(mean), 1e-3)) continue;
    for (const Eigen::Vector3d& n : normals) {
      s->sub_n_dot_l.push_back(n.dot(l));
      s->sub_n_dot_h.push_back(n.dot(h));
      s->sub_nx.push_back(n.x());
      s->sub_ny.push_back(n.y());
      s->sub_nz.push_back(n.z());
    }
    ++integrated;
  }
  s->footprint_begin[s->size()] = uint32_t(s->sub_nz.size());
  return integrated;
}

std::vector<PixelSamples> Subsample(const std::vector<PixelSamples>& samples, size_t target) {
  size_t total = 0;
  for (const auto& s : samples) total += s.size();
  if (total <= target || total == 0) return samples;
  const size_t stride = (total + target - 1) / target;
  std::vector<double> brightness;
  brightness.reserve(total);
  for (const auto& s : samples)
    for (size_t i = 0; i < s.size(); ++i)
      brightness.push_back(s.value[3 * i] + s.value[3 * i + 1] + s.value[3 * i + 2]);
  std::vector<double> sorted = brightness;
  const size_t q = size_t(0.99 * double(sorted.size() - 1));
  std::nth_element(sorted.begin(), sorted.begin() + q, sorted.end());
  const double bright = sorted[q];

  std::vector<PixelSamples> out;
  size_t k = 0;
  for (const auto& s : samples) {
    PixelSamples sub;
    sub.observation = s.observation;
    sub.v_dot_h = s.v_dot_h;
    for (size_t i = 0; i < s.size(); ++i, ++k) {
      if (k % stride != 0 && brightness[k] < bright) continue;
      sub.col.push_back(s.col[i]);
      sub.row.push_back(s.row[i]);
      sub.nx.push_back(s.nx[i]);
      sub.ny.push_back(s.ny[i]);
      sub.nz.push_back(s.nz[i]);
      sub.n_dot_l.push_back(s.n_dot_l[i]);
      sub.n_dot_h.push_back(s.n_dot_h[i]);
      for (int c = 0; c < 3; ++c) sub.value.push_back(s.value[3 * i + c]);
      sub.censored.push_back(s.censored[i]);
    }
    out.push_back(std::move(sub));
  }
  return out;
}

}  // namespace ctfit
