// Radial edge search and circle refinement (radial_refine.h).
#include "radial_refine.h"

#include <algorithm>
#include <cmath>

#include "ctfit/detect/circle_fit.h"

namespace ctfit::detect_internal {
namespace {

double Bilinear(const cv::Mat1f& m, double x, double y) {
  // (x, y) in image coordinates, pixel centres at +0.5.
  const double fx = x - 0.5, fy = y - 0.5;
  const int x0 = int(std::floor(fx)), y0 = int(std::floor(fy));
  const double ax = fx - x0, ay = fy - y0;
  auto at = [&](int cx, int cy) {
    cx = std::min(std::max(cx, 0), m.cols - 1);
    cy = std::min(std::max(cy, 0), m.rows - 1);
    return double(m(cy, cx));
  };
  return (1 - ay) * ((1 - ax) * at(x0, y0) + ax * at(x0 + 1, y0)) +
         ay * ((1 - ax) * at(x0, y0 + 1) + ax * at(x0 + 1, y0 + 1));
}

}  // namespace

// Sub-pixel silhouette points along rays from the circle's centre, searched
// within +-band_px of its radius, on the smoothed luminance. Each ray's edge is
// the peak of the radial derivative, refined by a parabola, and then, given an
// EdgeModel, by fitting the profile of `model_image` around it (which rays
// carry an edge is still decided on `smooth`). The derivative's noise level is
// measured beyond each ray's edge (on the background) unless given: a narrow
// band has too few such samples.
EdgeScan RadialEdges(const cv::Mat1f& smooth,
                     const Circle& c,
                     double band_px,
                     double noise,
                     const EdgeModel* model,
                     const cv::Mat1f* model_image,
                     int peaks_per_ray) {
  EdgeScan scan;
  constexpr double kStep = 0.25;            // px along the ray
  const double margin = model ? 4.0 : 0.0;  // room for the model's window
  const int samples = int(std::ceil(2 * (band_px + margin) / kStep)) + 1;
  scan.rays = std::clamp(int(std::round(2 * M_PI * c.radius_px / 1.5)), 90, 2400);
  struct Peak {
    double t, strength;
    int ray;
    bool primary;
  };
  std::vector<Peak> peaks;
  std::vector<double> profile(samples + 2), d(samples + 2), model_profile(samples + 2),
      away_derivatives;
  const double t0 = c.radius_px - band_px - margin - kStep;
  const int first = 1 + int(margin / kStep), last = samples - int(margin / kStep);
  for (int k = 0; k < scan.rays; ++k) {
    const double a = 2 * M_PI * (k + 0.5) / scan.rays;
    const double ux = std::cos(a), uy = std::sin(a);
    for (int s = 0; s < samples + 2; ++s) {
      const double t = t0 + s * kStep;
      const double x = c.cx_px + t * ux, y = c.cy_px + t * uy;
      const bool inside = x >= 0.5 && y >= 0.5 && x <= smooth.cols - 0.5 && y <= smooth.rows - 0.5;
      profile[s] = inside ? Bilinear(smooth, x, y) : NAN;  // outside the image: no evidence
      if (model) model_profile[s] = inside ? Bilinear(*model_image, x, y) : NAN;
    }
    int best = -1;
    double best_d = 0;
    for (int s = 1; s <= samples; ++s) {
      d[s] = (profile[s + 1] - profile[s - 1]) / (2 * kStep);
      if (!std::isfinite(d[s])) {
        d[s] = 0;
        continue;
      }
      if (s >= first && s <= last && std::abs(d[s]) > best_d) {
        best_d = std::abs(d[s]);
        best = s;
      }
    }
    if (best <= 1 || best >= samples) continue;
    // The strongest local maxima of |d| on the ray: more than one where a
    // consensus search is to pick the circle (a mirror ball's reflections
    // can outshine its rim on many rays).
    std::vector<int> maxima = {best};
    if (peaks_per_ray > 1) {
      std::vector<std::pair<double, int>> local;
      for (int s = std::max(first, 2); s <= std::min(last, samples - 1); ++s) {
        const double v = std::abs(d[s]);
        if (s != best && v > std::abs(d[s - 1]) && v >= std::abs(d[s + 1])) local.push_back({v, s});
      }
      std::sort(local.begin(), local.end(), std::greater<>());
      for (size_t j = 0; j < local.size() && int(maxima.size()) < peaks_per_ray; ++j)
        maxima.push_back(local[j].second);
    }
    if (noise <= 0 && k % 2 == 0) {
      const int away = int(std::ceil((3 * kSmoothingSigma + 1.5) / kStep));
      // Outside the edge only: inside, the shading's own slope (steep near
      // a lit rim) is signal, not noise.
      for (int s = best + away; s <= last; ++s) away_derivatives.push_back(std::abs(d[s]));
    }
    for (const int m : maxima) {
      const double ym = std::abs(d[m - 1]), y0p = std::abs(d[m]), yp = std::abs(d[m + 1]);
      const double curvature = ym - 2 * y0p + yp;
      const double offset = curvature < 0 ? 0.5 * (ym - yp) / curvature : 0.0;
      double t = t0 + (m + std::clamp(offset, -0.5, 0.5)) * kStep;
      if (model) {
        t = model->LocateEdge(model_profile, t0, kStep, t, 1.0, 4.0);
        if (!std::isfinite(t)) continue;
      }
      peaks.push_back({t, std::abs(d[m]), k, m == best});
    }
  }
  if (noise <= 0 && !away_derivatives.empty()) {
    std::nth_element(away_derivatives.begin(),
                     away_derivatives.begin() + away_derivatives.size() / 2,
                     away_derivatives.end());
    noise = away_derivatives[away_derivatives.size() / 2];
  }
  scan.noise = noise;
  // Keep rays whose edge stands out: above the derivative's noise and not
  // negligible next to this sphere's strong edges.
  std::vector<double> strengths;
  for (const Peak& p : peaks)
    if (p.primary && p.strength > 0) strengths.push_back(p.strength);
  if (strengths.empty()) return scan;
  const size_t q = size_t(0.9 * double(strengths.size() - 1));
  std::nth_element(strengths.begin(), strengths.begin() + q, strengths.end());
  // 3 x the median |d| is about 4.4 sigma for Gaussian noise; a ray that
  // passes on noise alone lands at random and the robust fit drops it.
  const double threshold = std::max(3.0 * noise, 0.08 * strengths[q]);
  for (const Peak& p : peaks) {
    if (p.strength <= threshold) continue;
    scan.rays_with_edge += p.primary;
    const double a = 2 * M_PI * (p.ray + 0.5) / scan.rays;
    scan.points.emplace_back(c.cx_px + p.t * std::cos(a), c.cy_px + p.t * std::sin(a));
  }
  return scan;
}

// Refines `guess` through searches of decreasing band width on `search`; with
// an edge model, the last search places each edge by fitting the model to
// the linear `smooth` (the model is linear in light, the log is not).
// `search` is the smoothed log luminance: there the step from a dim rim to a
// dark backdrop outweighs the shading's falloff from a bright face to the dim
// rim, which in linear values is the stronger edge and drags the circle
// inward on the unlit side (seen on DiLiGenT's ball). first_peaks > 1 offers
// the first search's consensus fit that many edges per ray.
std::optional<DetectedSphere> Refine(const cv::Mat1f& search,
                                     const cv::Mat1f& smooth,
                                     const Circle& guess,
                                     std::vector<double> bands,
                                     const EdgeModel* model,
                                     int first_peaks) {
  Circle c = guess;
  std::optional<CircleFit> fit;
  int rays = 0;
  double noise = 0.0;
  for (size_t i = 0; i < bands.size(); ++i) {
    const bool last = i + 1 == bands.size();
    const EdgeScan scan = RadialEdges(
        search, c, bands[i], noise, last ? model : nullptr, &smooth, i == 0 ? first_peaks : 1);
    noise = scan.noise;
    rays = scan.rays;
    // Too few edges on the first, widest search: no circle here worth the
    // narrower ones.
    if (i == 0 && scan.rays_with_edge < 0.15 * scan.rays) return std::nullopt;
    auto next = FitCircleRobust(scan.points, c, /*consensus=*/i == 0);
    if (!next || next->circle.radius_px <= 2 || !std::isfinite(next->circle.cx_px))
      return std::nullopt;
    if (std::hypot(next->circle.cx_px - c.cx_px, next->circle.cy_px - c.cy_px) > 0.5 * c.radius_px)
      return std::nullopt;
    fit = next;
    c = fit->circle;
  }
  DetectedSphere out;
  out.circle = c;
  out.edge_points = fit->inliers;
  out.rays = rays;
  out.residual_px = fit->residual_px;
  out.circle_covariance =
      fit->covariance + Eigen::Matrix3d::Identity() * (kDetectionFloorPx * kDetectionFloorPx);
  out.score = double(fit->inliers) / std::max(1, rays) / (1.0 + fit->residual_px);
  return out;
}

// Wide search first (a guess may be off by a pixel of a downscaled copy, or
// more), then narrow ones from the refined centre, where rays cross the edge
// squarely.
std::vector<double> CoarseBands(double radius) {
  return {std::max(4.0, 0.15 * radius),
          std::max(4.0, 0.1 * radius),
          std::max(3.0, 0.04 * radius),
          std::max(2.5, 0.02 * radius)};
}

// The edge model for the detector's profile blur; its tables take tens of
// milliseconds to build, so once per process.
const EdgeModel& ProfileEdgeModel() {
  static const EdgeModel model(kProfileSigma);
  return model;
}

}  // namespace ctfit::detect_internal
