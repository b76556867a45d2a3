// Radial edge search and circle refinement (radial_refine.h).
#include "radial_refine.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

#include "ctfit/detect/circle_fit.h"

namespace ctfit::detect_internal {

double Bilinear(const cv::Mat1f& m, double x, double y) {
  // (x, y) in image coordinates, pixel centres at +0.5.
  const double fx = x - 0.5, fy = y - 0.5;
  const int x0 = int(std::floor(fx)), y0 = int(std::floor(fy));
  const double ax = fx - x0, ay = fy - y0;
  if (x0 >= 0 && y0 >= 0 && x0 + 1 < m.cols && y0 + 1 < m.rows) {
    // Inside: no clamping (the same sum as below).
    const float* top = m.ptr<float>(y0) + x0;
    const float* bottom = m.ptr<float>(y0 + 1) + x0;
    return (1 - ay) * ((1 - ax) * double(top[0]) + ax * double(top[1])) +
           ay * ((1 - ax) * double(bottom[0]) + ax * double(bottom[1]));
  }
  auto at = [&](int cx, int cy) {
    cx = std::min(std::max(cx, 0), m.cols - 1);
    cy = std::min(std::max(cy, 0), m.rows - 1);
    return double(m(cy, cx));
  };
  return (1 - ay) * ((1 - ax) * at(x0, y0) + ax * at(x0 + 1, y0)) +
         ay * ((1 - ax) * at(x0, y0 + 1) + ax * at(x0 + 1, y0 + 1));
}

namespace {

constexpr double kStep = 0.25;  // px along the ray

// Where a ray's samples lie: t = t0 + s kStep px from the centre for s in
// [0, samples + 2). Edges are sought at s in [first, last], which leaves the
// edge model's window inside the samples.
struct RayLayout {
  double t0 = 0.0;
  int samples = 0;
  int first = 0, last = 0;
};

RayLayout LayoutFor(const Circle& c, const RadialSearch& search) {
  const double margin = search.model ? kModelWindowPx : 0.0;  // room for the model's window
  RayLayout r;
  r.samples = int(std::ceil(2 * (search.band_px + margin) / kStep)) + 1;
  r.t0 = c.radius_px - search.band_px - margin - kStep;
  r.first = 1 + int(margin / kStep);
  r.last = r.samples - int(margin / kStep);
  return r;
}

}  // namespace

double RayAngle(int k, int rays) { return 2 * M_PI * (k + 0.5) / rays; }

double TerminatorGapPx(const Circle& c,
                       const Eigen::Vector3d& light,
                       const Eigen::Vector2d& point) {
  const Eigen::Vector2d offset = point - Eigen::Vector2d(c.cx_px, c.cy_px);
  const double t = offset.norm();
  if (!(t > 0) || !(light.z() > 0)) return 0.0;
  // The ray's direction in the camera frame (y up; geometry/sphere.h), and
  // n.l = rho d + sqrt(1 - rho^2) l_z along it: zero at rho_t where d < 0.
  const double d = (offset.x() * light.x() - offset.y() * light.y()) / t;
  if (d >= 0) return 0.0;
  return c.radius_px * (1 - light.z() / std::hypot(light.z(), d));
}

namespace {

// A candidate edge on a ray: `t` px from the centre, |d| there, and whether
// it is the ray's strongest.
struct Peak {
  double t, strength;
  int ray;
  bool primary;
};

// The central-difference radial derivative d[s] for s in [1, samples] (0
// where the profile leaves the image), and the s in [first, last] of the
// largest |d| (-1 if d is 0 throughout).
int RadialDerivative(const std::vector<double>& profile,
                     const RayLayout& r,
                     std::vector<double>* d) {
  int best = -1;
  double best_d = 0;
  for (int s = 1; s <= r.samples; ++s) {
    (*d)[s] = (profile[s + 1] - profile[s - 1]) / (2 * kStep);
    if (!std::isfinite((*d)[s])) {
      (*d)[s] = 0;
      continue;
    }
    if (s >= r.first && s <= r.last && std::abs((*d)[s]) > best_d) {
      best_d = std::abs((*d)[s]);
      best = s;
    }
  }
  return best;
}

// The strongest local maxima of |d| on the ray, `best` first, at most
// `count`: more than one where a consensus search is to pick the circle (a
// mirror ball's reflections can outshine its rim on many rays).
std::vector<int> StrongestMaxima(const std::vector<double>& d,
                                 int best,
                                 const RayLayout& r,
                                 int count) {
  std::vector<int> maxima = {best};
  if (count <= 1) return maxima;
  std::vector<std::pair<double, int>> local;
  for (int s = std::max(r.first, 2); s <= std::min(r.last, r.samples - 1); ++s) {
    const double v = std::abs(d[s]);
    if (s != best && v > std::abs(d[s - 1]) && v >= std::abs(d[s + 1])) local.push_back({v, s});
  }
  std::sort(local.begin(), local.end(), std::greater<>());
  for (size_t j = 0; j < local.size() && int(maxima.size()) < count; ++j)
    maxima.push_back(local[j].second);
  return maxima;
}

// The sub-pixel position (px from the centre) of the maximum of |d| at
// sample m: the vertex of the parabola through it and its neighbours, then,
// given a model, the model's fit to `model_profile` there. Nothing where the
// model finds no edge.
std::optional<double> EdgePosition(const std::vector<double>& d,
                                   int m,
                                   const RayLayout& r,
                                   const RadialSearch& search,
                                   const std::vector<double>& model_profile) {
  const double ym = std::abs(d[m - 1]), y0p = std::abs(d[m]), yp = std::abs(d[m + 1]);
  const double curvature = ym - 2 * y0p + yp;
  const double offset = curvature < 0 ? 0.5 * (ym - yp) / curvature : 0.0;
  double t = r.t0 + (m + std::clamp(offset, -0.5, 0.5)) * kStep;
  if (search.model) {
    t = search.model->LocateEdge(model_profile, r.t0, kStep, t, 1.0, kModelWindowPx);
    if (!std::isfinite(t)) return std::nullopt;
  }
  return t;
}

// Casts the rays one by one, collecting their candidate edges and, where the
// noise level is to be measured, the derivative beyond each ray's edge.
class RayScanner {
 public:
  RayScanner(const cv::Mat1f& smooth, const Circle& c, const RadialSearch& search, int rays)
      : smooth_(smooth),
        c_(c),
        search_(search),
        rays_(rays),
        r_(LayoutFor(c, search)),
        profile_(r_.samples + 2),
        d_(r_.samples + 2),
        model_profile_(r_.samples + 2) {}

  void Scan(int k) {
    Sample(RayAngle(k, rays_));
    const int best = RadialDerivative(profile_, r_, &d_);
    if (best <= 1 || best >= r_.samples) return;
    if (search_.noise <= 0 && k % 2 == 0) {
      const int away = int(std::ceil((3 * kSmoothingSigma + 1.5) / kStep));
      // Outside the edge only: inside, the shading's own slope (steep near
      // a lit rim) is signal, not noise.
      for (int s = best + away; s <= r_.last; ++s) away_derivatives_.push_back(std::abs(d_[s]));
    }
    if (search_.model && search_.light) {
      PlaceUnderTheLight(k, best);
      return;
    }
    for (const int m : StrongestMaxima(d_, best, r_, search_.peaks_per_ray)) {
      const std::optional<double> t = EdgePosition(d_, m, r_, search_, model_profile_);
      if (t) peaks_.push_back({*t, std::abs(d_[m]), k, m == best});
    }
  }

  const std::vector<Peak>& peaks() const { return peaks_; }

  // Ray k's edge under the light (RadialSearch::light); `best` its strongest
  // peak.
  void PlaceUnderTheLight(int k, int best) {
    const double gap = TerminatorGap(k);
    if (gap > 0 && !search_.unlit_rims) return;
    double t = NAN;
    if (gap >= kTerminatorModelMinGapPx && gap < kTerminatorModelMaxGapPx) {
      const auto edge = search_.model->LocateUnlitEdge(
          model_profile_, r_.t0, kStep, c_.radius_px, search_.band_px, kModelWindowPx, gap);
      if (edge && edge->rim_z >= kMinRimZ) t = edge->edge;
    } else if (DarkerThanBackdrop()) {
      t = search_.model->LocateEdge(
          model_profile_, r_.t0, kStep, c_.radius_px, search_.band_px, kModelWindowPx);
      if (std::isfinite(t) &&
          search_.model->RimZ(model_profile_, r_.t0, kStep, c_.radius_px, kModelWindowPx, t, 0.0) <
              kMinRimZ)
        t = NAN;
    } else if (const auto at_peak = EdgePosition(d_, best, r_, search_, model_profile_)) {
      peaks_.push_back({*at_peak, std::abs(d_[best]), k, true});
      return;
    }
    if (std::isfinite(t)) peaks_.push_back({t, DerivativeAt(t), k, true});
  }

  // |d| interpolated at t px from the centre: the strength of an edge the
  // model placed, which KeepStrongEdges judges as it judges the peaks.
  double DerivativeAt(double t) const {
    const double f = std::clamp((t - r_.t0) / kStep, 1.0, double(r_.samples) - 1e-9);
    const int s = int(f);
    return std::abs((1 - (f - s)) * d_[s] + (f - s) * d_[s + 1]);
  }

  // Whether the model's profile dips below the backdrop's level ([r + 2,
  // r + 4] px) anywhere from 3 px inside the circle to 0.5 px outside it:
  // the lit rim is darker than the backdrop, even where the circle is still
  // a pixel or two inside the rim (a bright rim's blurred edge stays above a
  // dark backdrop there).
  bool DarkerThanBackdrop() const {
    double lowest = INFINITY, out = 0;
    int n_out = 0;
    for (int s = 0; s < r_.samples + 2; ++s) {
      const double x = r_.t0 + s * kStep - c_.radius_px;
      if (!std::isfinite(model_profile_[s])) continue;
      if (x >= -3.0 && x <= 0.5) lowest = std::min(lowest, model_profile_[s]);
      if (x >= 2.0 && x <= 4.0) out += model_profile_[s], ++n_out;
    }
    return n_out > 0 && std::isfinite(lowest) && out / n_out > lowest;
  }

  // The terminator's distance inside the rim on ray k (0 where the rim is lit).
  double TerminatorGap(int k) const {
    const double a = RayAngle(k, rays_);
    const Eigen::Vector2d rim(c_.cx_px + c_.radius_px * std::cos(a),
                              c_.cy_px + c_.radius_px * std::sin(a));
    return TerminatorGapPx(c_, *search_.light, rim);
  }
  std::vector<double>& away_derivatives() { return away_derivatives_; }

 private:
  // The profile (and the model image's) along the ray; NaN outside the
  // image: no evidence there.
  void Sample(double angle) {
    const double ux = std::cos(angle), uy = std::sin(angle);
    for (int s = 0; s < r_.samples + 2; ++s) {
      const double t = r_.t0 + s * kStep;
      const double x = c_.cx_px + t * ux, y = c_.cy_px + t * uy;
      const bool inside =
          x >= 0.5 && y >= 0.5 && x <= smooth_.cols - 0.5 && y <= smooth_.rows - 0.5;
      profile_[s] = inside ? Bilinear(smooth_, x, y) : NAN;
      if (search_.model) model_profile_[s] = inside ? Bilinear(*search_.model_image, x, y) : NAN;
    }
  }

  const cv::Mat1f& smooth_;
  const Circle& c_;
  const RadialSearch& search_;
  const int rays_;
  const RayLayout r_;
  std::vector<double> profile_, d_, model_profile_;
  std::vector<Peak> peaks_;
  std::vector<double> away_derivatives_;
};

double MedianInPlace(std::vector<double>* v) {
  std::nth_element(v->begin(), v->begin() + v->size() / 2, v->end());
  return (*v)[v->size() / 2];
}

// Keeps the edges that stand out: above the derivative's noise and not
// negligible next to this sphere's strong edges.
void KeepStrongEdges(const std::vector<Peak>& peaks, const Circle& c, EdgeScan* scan) {
  std::vector<double> strengths;
  for (const Peak& p : peaks)
    if (p.primary && p.strength > 0) strengths.push_back(p.strength);
  if (strengths.empty()) return;
  const size_t q = size_t(0.9 * double(strengths.size() - 1));
  std::nth_element(strengths.begin(), strengths.begin() + q, strengths.end());
  // 3 x the median |d| is about 4.4 sigma for Gaussian noise; a ray that
  // passes on noise alone lands at random and the robust fit drops it.
  const double threshold = std::max(3.0 * scan->noise, 0.08 * strengths[q]);
  for (const Peak& p : peaks) {
    if (p.strength <= threshold) continue;
    scan->rays_with_edge += p.primary;
    const double a = RayAngle(p.ray, scan->rays);
    scan->points.emplace_back(c.cx_px + p.t * std::cos(a), c.cy_px + p.t * std::sin(a));
  }
}

}  // namespace

DetectedSphere FromFit(const CircleFit& fit, int rays) {
  DetectedSphere out;
  out.circle = fit.circle;
  out.edge_points = fit.inliers;
  out.rays = rays;
  out.residual_px = fit.residual_px;
  out.circle_covariance =
      fit.covariance + Eigen::Matrix3d::Identity() * (kDetectionFloorPx * kDetectionFloorPx);
  out.score = double(fit.inliers) / std::max(1, rays) / (1.0 + fit.residual_px);
  return out;
}

bool OnTerminator(const Circle& c, const Eigen::Vector3d& light, const Eigen::Vector2d& point) {
  const double gap = TerminatorGapPx(c, light, point);
  const double t = (point - Eigen::Vector2d(c.cx_px, c.cy_px)).norm();
  return gap >= kTerminatorMinGapPx && t < c.radius_px - 0.5 * gap;
}

void DropTerminatorEdges(const Circle& c,
                         const Eigen::Vector3d& light,
                         bool consensus,
                         EdgeScan* scan) {
  std::vector<Eigen::Vector2d> lit;
  for (const auto& p : scan->points)
    if (TerminatorGapPx(c, light, p) < kTerminatorMinGapPx) lit.push_back(p);
  // The lit rim alone may be a short arc (a sphere cut by the picture's
  // border on its lit side): a judge that strays from the search's circle by
  // more than a tenth of its radius is not trusted.
  const auto lit_fit = lit.size() >= 10 ? FitCircleRobust(lit, c, consensus) : std::nullopt;
  const bool near = lit_fit &&
                    std::hypot(lit_fit->circle.cx_px - c.cx_px, lit_fit->circle.cy_px - c.cy_px) <=
                        0.1 * c.radius_px &&
                    std::abs(lit_fit->circle.radius_px - c.radius_px) <= 0.1 * c.radius_px;
  const Circle judge = near ? lit_fit->circle : c;
  auto& points = scan->points;
  points.erase(
      std::remove_if(points.begin(),
                     points.end(),
                     [&](const Eigen::Vector2d& p) { return OnTerminator(judge, light, p); }),
      points.end());
}

EdgeScan RadialEdges(const cv::Mat1f& smooth, const Circle& c, const RadialSearch& search) {
  EdgeScan scan;
  scan.rays = std::clamp(int(std::round(2 * M_PI * c.radius_px / 1.5)), 90, 2400);
  RayScanner scanner(smooth, c, search, scan.rays);
  for (int k = 0; k < scan.rays; ++k) scanner.Scan(k);
  scan.noise = search.noise;
  if (scan.noise <= 0 && !scanner.away_derivatives().empty())
    scan.noise = MedianInPlace(&scanner.away_derivatives());
  KeepStrongEdges(scanner.peaks(), c, &scan);
  return scan;
}

// Refines `guess` through searches of decreasing band width on `search`; with
// an edge model, the last search places each edge by fitting the model to
// the linear `smooth` (the model is linear in light, the log is not).
// `search` is the smoothed log luminance: there the step from a dim rim to a
// dark backdrop outweighs the shading's falloff from a bright face to the dim
// rim, which in linear values is the stronger edge and drags the circle
// inward on the unlit side. first_peaks > 1 offers
// the first search's consensus fit that many edges per ray. A first fit
// with fewer inliers than min_first_support of the rays ends the search
// (a circle on texture rarely gains them in the narrower searches).
std::optional<DetectedSphere> Refine(const cv::Mat1f& search,
                                     const cv::Mat1f& smooth,
                                     const Circle& guess,
                                     std::vector<double> bands,
                                     const EdgeModel* model,
                                     int first_peaks,
                                     double min_first_support,
                                     const Eigen::Vector3d* light,
                                     double* noise_out) {
  Circle c = guess;
  std::optional<CircleFit> fit;
  int rays = 0;
  double noise = 0.0;
  for (size_t i = 0; i < bands.size(); ++i) {
    const bool last = i + 1 == bands.size();
    EdgeScan scan = RadialEdges(
        search, c, {bands[i], noise, last ? model : nullptr, &smooth, i == 0 ? first_peaks : 1});
    if (light) DropTerminatorEdges(c, *light, /*consensus=*/i == 0, &scan);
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
    if (i == 0 && next->inliers < min_first_support * scan.rays) return std::nullopt;
    fit = next;
    c = fit->circle;
  }
  if (noise_out) *noise_out = noise;
  return FromFit(*fit, rays);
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

std::optional<DetectedSphere> RefineOnLevels(SearchLevels& levels,
                                             const Circle& guess,
                                             int first_peaks,
                                             double min_first_support) {
  int f = 1;
  while (guess.radius_px / f > kLevelRadiusPx) f *= 2;
  const cv::Mat1f& search = levels.Level(1);
  if (f == 1) {
    return Refine(search,
                  search,
                  guess,
                  CoarseBands(guess.radius_px),
                  nullptr,
                  first_peaks,
                  min_first_support);
  }
  // Level pixel i covers [i f, (i + 1) f) of the copy: coordinates scale by f.
  const cv::Mat1f& level = levels.Level(f);
  const Circle small{guess.cx_px / f, guess.cy_px / f, guess.radius_px / f};
  const auto coarse = Refine(
      level, level, small, CoarseBands(small.radius_px), nullptr, first_peaks, min_first_support);
  if (!coarse) return std::nullopt;
  const Circle& c = coarse->circle;
  const Circle start{c.cx_px * f, c.cy_px * f, c.radius_px * f};
  // The first band reaches a few level pixels; the last is CoarseBands' own.
  return Refine(search,
                search,
                start,
                {std::max(4.0, 1.5 * f), CoarseBands(start.radius_px).back()},
                nullptr,
                1,
                min_first_support);
}

// The edge model for the detector's profile blur; its tables take tens of
// milliseconds to build, so once per process.
const EdgeModel& ProfileEdgeModel() {
  static const EdgeModel model(kProfileSigma);
  return model;
}

}  // namespace ctfit::detect_internal
