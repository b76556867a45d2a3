#include "ctfit/detect/sphere_detector.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "ctfit/detect/circle_fit.h"
#include "ctfit/detect/edge_model.h"

namespace ctfit {
namespace {

// Rec. 709 luminance of the linear image. Refinement works on linear values:
// a pixel the silhouette crosses is then the coverage-weighted mean of sphere
// and background, so the edge sits at the middle of the ramp; in a gamma
// encoding it would not.
cv::Mat1f Luminance(const Image& image) {
  cv::Mat1f lum(image.height, image.width);
  for (int row = 0; row < image.height; ++row) {
    float* out = lum.ptr<float>(row);
    for (int col = 0; col < image.width; ++col) {
      const float* p = image.At(col, row);
      const float y = 0.2126f * p[0] + 0.7152f * p[1] + 0.0722f * p[2];
      out[col] = std::isfinite(y) ? y : 0.0f;
    }
  }
  return lum;
}

double Percentile(const cv::Mat1f& m, double q) {
  // A strided sample is plenty for an exposure level.
  std::vector<float> v;
  const size_t step = std::max<size_t>(1, m.total() / 200000);
  for (size_t i = 0; i < m.total(); i += step) v.push_back(m(int(i / m.cols), int(i % m.cols)));
  const size_t k = size_t(q * double(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[k];
}

// 8-bit display copy for Hough: exposure to the 99.5th percentile, gamma 2.2,
// longer side at most max_side. Returns the scale (full-res px per copy px).
// The luminance averaged over f x f blocks (partial blocks at the right and
// bottom edges average what they cover), computed straight from the image:
// at 24 MP a full-resolution luminance image cost more than detection needs.
// Copy pixel i covers [i f, (i + 1) f) of the image.
cv::Mat1f BlockLuminance(const Image& image, cv::Rect roi, int f) {
  const int w = (roi.width + f - 1) / f, h = (roi.height + f - 1) / f;
  cv::Mat1f sum = cv::Mat1f::zeros(h, w), count = cv::Mat1f::zeros(h, w);
  for (int row = roi.y; row < roi.y + roi.height; ++row) {
    float* s = sum.ptr<float>((row - roi.y) / f);
    float* n = count.ptr<float>((row - roi.y) / f);
    for (int col = roi.x; col < roi.x + roi.width; ++col) {
      const float* p = image.At(col, row);
      const float y = 0.2126f * p[0] + 0.7152f * p[1] + 0.0722f * p[2];
      if (!std::isfinite(y)) continue;
      s[(col - roi.x) / f] += y;
      n[(col - roi.x) / f] += 1.0f;
    }
  }
  return cv::Mat1f(sum / cv::max(count, 1.0f));
}

// 8-bit display copy for Hough: exposure to `white`, gamma 2.2.
cv::Mat1b ToneMapForHough(const cv::Mat1f& small, double white) {
  cv::Mat1b out(small.rows, small.cols);
  for (int r = 0; r < small.rows; ++r) {
    for (int c = 0; c < small.cols; ++c) {
      const double v = std::min(1.0, std::max(0.0, small(r, c) / white));
      out(r, c) = cv::saturate_cast<uchar>(255.0 * std::pow(v, 1.0 / 2.2));
    }
  }
  return out;
}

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
  return (1 - ay) * ((1 - ax) * at(x0, y0) + ax * at(x0 + 1, y0)) + ay * ((1 - ax) * at(x0, y0 + 1) + ax * at(x0 + 1, y0 + 1));
}

struct EdgeScan {
  std::vector<Eigen::Vector2d> points;
  int rays = 0;
  double noise = 0.0;  // median |radial derivative| away from the edges
};

// The detector's smoothing of the luminance before sampling profiles, and
// the total blur of a profile it implies: the smoothing, a pixel's footprint
// (variance 1/12 in any direction) and bilinear interpolation (about 1/6).
constexpr double kSmoothingSigma = 1.0;
const double kProfileSigma = std::sqrt(kSmoothingSigma * kSmoothingSigma + 1.0 / 12 + 1.0 / 6);

// Sub-pixel silhouette points along rays from the circle's centre, searched
// within +-band_px of its radius, on the smoothed luminance. Each ray's edge is
// the peak of the radial derivative, refined by a parabola, and then, given an
// EdgeModel, by fitting the profile of `model_image` around it (which rays
// carry an edge is still decided on `smooth`). The derivative's noise level is
// measured beyond each ray's edge (on the background) unless given: a narrow
// band has too few such samples.
EdgeScan RadialEdges(const cv::Mat1f& smooth, const Circle& c, double band_px, double noise,
                     const EdgeModel* model, const cv::Mat1f* model_image) {
  EdgeScan scan;
  constexpr double kStep = 0.25;  // px along the ray
  const double margin = model ? 4.0 : 0.0;  // room for the model's window
  const int samples = int(std::ceil(2 * (band_px + margin) / kStep)) + 1;
  scan.rays = std::clamp(int(std::round(2 * M_PI * c.radius_px / 1.5)), 90, 2400);
  struct Peak { double t, strength; };
  std::vector<Peak> peaks(scan.rays, {0, 0});
  std::vector<double> profile(samples + 2), d(samples + 2), model_profile(samples + 2), away_derivatives;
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
      if (!std::isfinite(d[s])) { d[s] = 0; continue; }
      if (s >= first && s <= last && std::abs(d[s]) > best_d) { best_d = std::abs(d[s]); best = s; }
    }
    if (best <= 1 || best >= samples) continue;
    if (noise <= 0 && k % 2 == 0) {
      const int away = int(std::ceil((3 * kSmoothingSigma + 1.5) / kStep));
      // Outside the edge only: inside, the shading's own slope (steep near
      // a lit rim) is signal, not noise.
      for (int s = best + away; s <= last; ++s) away_derivatives.push_back(std::abs(d[s]));
    }
    const double ym = std::abs(d[best - 1]), y0p = std::abs(d[best]), yp = std::abs(d[best + 1]);
    const double curvature = ym - 2 * y0p + yp;
    const double offset = curvature < 0 ? 0.5 * (ym - yp) / curvature : 0.0;
    double t = t0 + (best + std::clamp(offset, -0.5, 0.5)) * kStep;
    if (model) {
      t = model->LocateEdge(model_profile, t0, kStep, t, 1.0, 4.0);
      if (!std::isfinite(t)) continue;
    }
    peaks[k] = {t, best_d};
  }
  if (noise <= 0 && !away_derivatives.empty()) {
    std::nth_element(away_derivatives.begin(), away_derivatives.begin() + away_derivatives.size() / 2,
                     away_derivatives.end());
    noise = away_derivatives[away_derivatives.size() / 2];
  }
  scan.noise = noise;
  // Keep rays whose edge stands out: above the derivative's noise and not
  // negligible next to this sphere's strong edges.
  std::vector<double> strengths;
  for (const Peak& p : peaks) if (p.strength > 0) strengths.push_back(p.strength);
  if (strengths.empty()) return scan;
  const size_t q = size_t(0.9 * double(strengths.size() - 1));
  std::nth_element(strengths.begin(), strengths.begin() + q, strengths.end());
  // 3 x the median |d| is about 4.4 sigma for Gaussian noise; a ray that
  // passes on noise alone lands at random and the robust fit drops it.
  const double threshold = std::max(3.0 * noise, 0.08 * strengths[q]);
  for (int k = 0; k < scan.rays; ++k) {
    if (peaks[k].strength <= threshold) continue;
    const double a = 2 * M_PI * (k + 0.5) / scan.rays;
    scan.points.emplace_back(c.cx_px + peaks[k].t * std::cos(a), c.cy_px + peaks[k].t * std::sin(a));
  }
  return scan;
}

// Refines `guess` through searches of decreasing band width on `search`; with
// an edge model, the last search places each edge by fitting the model to
// the linear `smooth` (the model is linear in light, the log is not).
// `search` is the smoothed log luminance: there the step from a dim rim to a
// dark backdrop outweighs the shading's falloff from a bright face to the dim
// rim, which in linear values is the stronger edge and drags the circle
// inward on the unlit side (seen on DiLiGenT's ball).
std::optional<DetectedSphere> Refine(const cv::Mat1f& search, const cv::Mat1f& smooth, const Circle& guess,
                                     std::vector<double> bands, const EdgeModel* model) {
  Circle c = guess;
  std::optional<CircleFit> fit;
  int rays = 0;
  double noise = 0.0;
  for (size_t i = 0; i < bands.size(); ++i) {
    const bool last = i + 1 == bands.size();
    const EdgeScan scan = RadialEdges(search, c, bands[i], noise, last ? model : nullptr, &smooth);
    noise = scan.noise;
    rays = scan.rays;
    // Too few edges on the first, widest search: no circle here worth the
    // narrower ones.
    if (i == 0 && scan.points.size() < 0.15 * scan.rays) return std::nullopt;
    auto next = FitCircleRobust(scan.points, c, /*consensus=*/i == 0);
    if (!next || next->circle.radius_px <= 2 || !std::isfinite(next->circle.cx_px)) return std::nullopt;
    if (std::hypot(next->circle.cx_px - c.cx_px, next->circle.cy_px - c.cy_px) > 0.5 * c.radius_px) return std::nullopt;
    fit = next;
    c = fit->circle;
  }
  DetectedSphere out;
  out.circle = c;
  out.edge_points = fit->inliers;
  out.rays = rays;
  out.residual_px = fit->residual_px;
  out.score = double(fit->inliers) / std::max(1, rays) / (1.0 + fit->residual_px);
  return out;
}

// Wide search first (a guess may be off by a pixel of a downscaled copy, or
// more), then narrow ones from the refined centre, where rays cross the edge
// squarely.
std::vector<double> CoarseBands(double radius) {
  return {std::max(4.0, 0.15 * radius), std::max(4.0, 0.1 * radius), std::max(3.0, 0.04 * radius),
          std::max(2.5, 0.02 * radius)};
}

cv::Mat1f Smooth(const cv::Mat1f& m) {
  cv::Mat1f out;
  cv::GaussianBlur(m, out, cv::Size(0, 0), kSmoothingSigma, kSmoothingSigma, cv::BORDER_REPLICATE);
  return out;
}

// Noise standard deviation of an image (J. Immerkaer, "Fast noise variance
// estimation", CVIU 64(2), 1996): the mean |response| to a mask that cancels
// planes and quadratics, times sqrt(pi/2)/6.
double NoiseSigma(const cv::Mat1f& m) {
  if (m.rows < 3 || m.cols < 3) return 0.0;
  const cv::Mat1f mask = (cv::Mat1f(3, 3) << 1, -2, 1, -2, 4, -2, 1, -2, 1);
  cv::Mat1f response;
  cv::filter2D(m, response, CV_32F, mask, cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);
  const double mean_abs = cv::mean(cv::abs(response))[0];
  return std::sqrt(M_PI / 2) / 6.0 * mean_abs;
}

// The log's offset, as a fraction of the white level. It must be large
// enough that the terminator of a sphere with no ambient light (where the
// shading rises linearly from 0, an infinite step in log L) does not outweigh
// the silhouette, and small enough that a dim rim on a black backdrop still
// does: 3% does both (0.2% found the terminator on a plain 128 px render).
constexpr double kLogOffset = 0.03;

// log(L + eps) of a linear luminance. eps keeps the noise of dark regions
// from dominating: at least 3 noise sigmas, and kLogOffset of the white level.
cv::Mat1f LogLuminance(const cv::Mat1f& lum, double white) {
  cv::Mat1f out;
  cv::max(lum, 0.0f, out);
  out += float(std::max(kLogOffset * white, 3.0 * NoiseSigma(lum)));
  cv::log(out, out);
  return out;
}

// Candidates from segmentation, which Hough's radius estimate cannot match on
// noisy images: Otsu's threshold of the display copy, both polarities (a lit
// sphere on a dark backdrop, a dark one on a bright backdrop), each region's
// equal-area circle and its enclosing circle (for a lit crescent).
std::vector<Circle> BlobCandidates(const cv::Mat1b& display, double min_r, double max_r) {
  std::vector<Circle> out;
  cv::Mat1b binary;
  cv::threshold(display, binary, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
  for (int polarity = 0; polarity < 2; ++polarity) {
    cv::Mat1b region = polarity == 0 ? binary : cv::Mat1b(255 - binary);
    cv::morphologyEx(region, region, cv::MORPH_OPEN, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(3, 3)));
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(region, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
    for (const auto& contour : contours) {
      const double area = cv::contourArea(contour);
      if (area < M_PI * min_r * min_r * 0.3) continue;
      cv::Point2f centre;
      float enclosing = 0;
      cv::minEnclosingCircle(contour, centre, enclosing);
      if (enclosing > 1.3 * max_r || area < 0.3 * M_PI * enclosing * enclosing) continue;
      // Contour points are pixel indices; ctfit's centres are at +0.5.
      out.push_back({centre.x + 0.5, centre.y + 0.5, enclosing});
      const cv::Moments mo = cv::moments(contour);
      if (mo.m00 > 0) out.push_back({mo.m10 / mo.m00 + 0.5, mo.m01 / mo.m00 + 0.5, std::sqrt(area / M_PI)});
    }
  }
  return out;
}

// Hough's circles in vote order, in ctfit's pixel convention.
std::vector<Circle> HoughProposals(const cv::Mat1b& image, double min_r, double max_r) {
  std::vector<cv::Vec3f> found;
  const int lo = int(std::floor(min_r)), hi = int(std::ceil(max_r));
  // Accumulator threshold proportional to the smallest circumference sought:
  // a quarter of its edge pixels must vote.
  const double votes = std::max(10.0, 0.25 * 2 * M_PI * lo);
  cv::HoughCircles(image, found, cv::HOUGH_GRADIENT, 1, std::max(4, lo), 60, votes, lo, hi);
  // An empty result may only mean the threshold was high for this image.
  if (found.empty()) cv::HoughCircles(image, found, cv::HOUGH_GRADIENT, 1, std::max(4, lo), 30, 0.5 * votes, lo, hi);
  std::vector<Circle> out;
  // OpenCV puts pixel i's centre at i, ctfit at i + 0.5.
  for (const cv::Vec3f& f : found) out.push_back({f[0] + 0.5, f[1] + 0.5, f[2]});
  return out;
}

// The smoothed linear and log luminance in a ring around a circle, in the
// circle's bounding box (origin x0, y0), computed only in the 64 px tiles the
// ring crosses: at 24 MP the whole-image smoothing took 1.3 s, the ring's
// tiles a few hundredths.
struct RingImages {
  cv::Mat1f smooth, search;
  int x0 = 0, y0 = 0;
};

RingImages SmoothRing(const Image& image, const Circle& c, double inner, double outer, double white) {
  const cv::Rect whole(0, 0, image.width, image.height);
  RingImages ring;
  ring.x0 = std::max(0, int(std::floor(c.cx_px - outer)));
  ring.y0 = std::max(0, int(std::floor(c.cy_px - outer)));
  const int x1 = std::min(image.width, int(std::ceil(c.cx_px + outer)) + 1);
  const int y1 = std::min(image.height, int(std::ceil(c.cy_px + outer)) + 1);
  if (x1 <= ring.x0 || y1 <= ring.y0) return ring;
  // Left uninitialised outside the ring's tiles: the rays never sample there
  // (the caller's reach covers every sample and its bilinear neighbours), and
  // zeroing the whole box cost a 72 MB memset at 24 MP.
  ring.smooth.create(y1 - ring.y0, x1 - ring.x0);
  ring.search.create(y1 - ring.y0, x1 - ring.x0);
  constexpr int kTile = 64;
  const int pad = int(std::ceil(4 * kSmoothingSigma)) + 1;
  std::vector<cv::Rect> tiles;
  for (int ty = ring.y0; ty < y1; ty += kTile) {
    for (int tx = ring.x0; tx < x1; tx += kTile) {
      const cv::Rect t(tx, ty, std::min(kTile, x1 - tx), std::min(kTile, y1 - ty));
      // Nearest and farthest points of the tile from the centre.
      const double nx = std::clamp(c.cx_px, double(t.x), double(t.x + t.width)) - c.cx_px;
      const double ny = std::clamp(c.cy_px, double(t.y), double(t.y + t.height)) - c.cy_px;
      const double fx = std::max(std::abs(t.x - c.cx_px), std::abs(t.x + t.width - c.cx_px));
      const double fy = std::max(std::abs(t.y - c.cy_px), std::abs(t.y + t.height - c.cy_px));
      if (std::hypot(nx, ny) <= outer && std::hypot(fx, fy) >= inner) tiles.push_back(t);
    }
  }
  // Each tile's luminance with the smoothing's margin, from the image.
  std::vector<cv::Rect> padded_tiles;
  std::vector<cv::Mat1f> tile_lum;
  std::vector<double> noise;
  for (const cv::Rect& t : tiles) {
    padded_tiles.push_back(cv::Rect(t.x - pad, t.y - pad, t.width + 2 * pad, t.height + 2 * pad) & whole);
    tile_lum.push_back(BlockLuminance(image, padded_tiles.back(), 1));
    noise.push_back(NoiseSigma(tile_lum.back()));
  }
  std::nth_element(noise.begin(), noise.begin() + noise.size() / 2, noise.end());
  const float eps = float(std::max(kLogOffset * white, 3.0 * (noise.empty() ? 0.0 : noise[noise.size() / 2])));
  for (size_t k = 0; k < tiles.size(); ++k) {
    const cv::Rect& t = tiles[k];
    const cv::Rect& padded = padded_tiles[k];
    const cv::Mat1f& lum = tile_lum[k];
    const cv::Rect inside(t.x - padded.x, t.y - padded.y, t.width, t.height);
    const cv::Rect target(t.x - ring.x0, t.y - ring.y0, t.width, t.height);
    cv::Mat1f blurred;
    cv::GaussianBlur(lum, blurred, cv::Size(0, 0), kSmoothingSigma, kSmoothingSigma, cv::BORDER_REPLICATE);
    blurred(inside).copyTo(ring.smooth(target));
    cv::Mat1f logged;
    cv::max(lum, 0.0f, logged);
    logged += eps;
    cv::log(logged, logged);
    cv::GaussianBlur(logged, blurred, cv::Size(0, 0), kSmoothingSigma, kSmoothingSigma, cv::BORDER_REPLICATE);
    blurred(inside).copyTo(ring.search(target));
  }
  return ring;
}

// The edge model for the detector's profile blur; its tables take tens of
// milliseconds to build, so once per process.
const EdgeModel& ProfileEdgeModel() {
  static const EdgeModel model(kProfileSigma);
  return model;
}

// Ranking: the amount of edge evidence (points on the circle, discounted by
// their scatter), not the share of rays: a small highlight or blob is a
// perfect little circle, while a dark chrome ball shows only part of its rim.
bool MoreEvidence(const DetectedSphere& a, const DetectedSphere& b) {
  return a.edge_points / (1.0 + a.residual_px) > b.edge_points / (1.0 + b.residual_px);
}

// Spheres do not nest or overlap much: a circle that mostly lies inside a
// better one, or shares its centre, is the same sphere or a feature on it.
bool Duplicates(const Circle& s, const Circle& a) {
  const double d = std::hypot(s.cx_px - a.cx_px, s.cy_px - a.cy_px);
  const double big = std::max(s.radius_px, a.radius_px), small = std::min(s.radius_px, a.radius_px);
  return d + 0.5 * small <= big || d < 0.5 * big;
}

}  // namespace

void DetectOptions::Check() const {
  if (min_radius_px < 0 || max_radius_px < 0 || (max_radius_px > 0 && max_radius_px < min_radius_px)) {
    throw std::invalid_argument("radius range [" + std::to_string(min_radius_px) + ", " +
                                std::to_string(max_radius_px) + "] px is empty or negative");
  }
  if (max_spheres < 1 || hough_max_side < 64) throw std::invalid_argument("bad detection options");
}

std::optional<DetectedSphere> RefineSphere(const Image& image, const Circle& guess) {
  guess.Check();
  const EdgeModel& model = ProfileEdgeModel();
  std::vector<double> bands = CoarseBands(guess.radius_px);
  bands.push_back(2.0);
  const cv::Mat1f lum = Luminance(image);
  return Refine(Smooth(LogLuminance(lum, std::max(1e-6, Percentile(lum, 0.995)))), Smooth(lum), guess, bands, &model);
}

std::vector<DetectedSphere> DetectSpheres(const Image& image, const DetectOptions& options) {
  options.Check();
  // The copy Hough and the first refinement run on: whole-pixel blocks, so
  // copy coordinates map to the image by one factor.
  const int factor = std::max(1, int(std::floor(double(std::max(image.width, image.height)) / options.hough_max_side)));
  const double scale = factor;
  const cv::Mat1f small_lum = BlockLuminance(image, cv::Rect(0, 0, image.width, image.height), factor);
  const cv::Mat1b display = ToneMapForHough(small_lum, std::max(1e-6, Percentile(small_lum, 0.995)));
  const double shorter = std::min(image.width, image.height);
  const double min_r = options.min_radius_px > 0 ? options.min_radius_px : std::max(8.0, 0.02 * shorter);
  const double max_r = options.max_radius_px > 0 ? options.max_radius_px : 0.6 * shorter;

  cv::Mat1b blurred;
  cv::GaussianBlur(display, blurred, cv::Size(0, 0), 1.0);
  const double min_r_small = std::max(3.0, min_r / scale);
  const double max_r_small = std::max(min_r_small + 1, max_r / scale);

  // Proposals from three sources, each in its own order of merit:
  // segmentation (largest regions first), Hough on a coarse copy where
  // background texture averages out (large spheres), Hough on the copy.
  std::vector<Circle> blobs = BlobCandidates(blurred, min_r_small, max_r_small);
  std::sort(blobs.begin(), blobs.end(), [](const Circle& a, const Circle& b) { return a.radius_px > b.radius_px; });
  std::vector<Circle> coarse_hough;
  constexpr int kCoarseSide = 160;
  if (std::max(blurred.cols, blurred.rows) > 1.5 * kCoarseSide) {
    const double f = double(std::max(blurred.cols, blurred.rows)) / kCoarseSide;
    cv::Mat1b tiny;
    cv::resize(display, tiny, cv::Size(int(std::round(blurred.cols / f)), int(std::round(blurred.rows / f))), 0, 0,
               cv::INTER_AREA);
    cv::GaussianBlur(tiny, tiny, cv::Size(0, 0), 1.0);
    const double lo = std::max(8.0, min_r_small / f);
    if (lo < max_r_small / f) {
      for (const Circle& c : HoughProposals(tiny, lo, max_r_small / f)) {
        coarse_hough.push_back({c.cx_px * f, c.cy_px * f, c.radius_px * f});
      }
    }
  }
  const std::vector<Circle> fine_hough = HoughProposals(blurred, min_r_small, max_r_small);
  std::vector<Circle> proposals;
  const std::vector<Circle>* sources[] = {&blobs, &coarse_hough, &fine_hough};
  const size_t quota[] = {6, 6, 16};
  for (int k = 0; k < 3; ++k) {
    for (size_t i = 0; i < std::min(quota[k], sources[k]->size()); ++i) proposals.push_back((*sources[k])[i]);
  }
  std::vector<Circle> candidates;
  constexpr size_t max_candidates = 24;
  for (const Circle& c : proposals) {
    bool fresh = true;
    for (const Circle& k : candidates) {
      fresh = fresh && !(std::hypot(c.cx_px - k.cx_px, c.cy_px - k.cy_px) < 0.08 * k.radius_px &&
                         std::abs(c.radius_px - k.radius_px) < 0.08 * k.radius_px);
    }
    if (fresh) candidates.push_back(c);
    if (candidates.size() >= max_candidates) break;
  }

  // Stage 1, on the copy: refine every candidate, keep the supported ones,
  // drop duplicates. Cheap, since the copy is small.
  const double white = std::max(1e-6, Percentile(small_lum, 0.995));
  const cv::Mat1f small_search = Smooth(LogLuminance(small_lum, white));
  std::vector<DetectedSphere> coarse;
  for (const Circle& guess : candidates) {
    auto s = Refine(small_search, small_search, guess, CoarseBands(guess.radius_px), nullptr);
    if (!s) continue;
    const double support = double(s->edge_points) / s->rays;
    // Loose here: the copy only has to bring the search within reach of
    // the full-resolution refinement, which applies the real limits.
    if (support >= options.min_support && s->residual_px <= 2 * options.max_residual_px &&
        s->circle.radius_px * scale >= 0.8 * min_r && s->circle.radius_px * scale <= 1.2 * max_r) {
      coarse.push_back(*s);
    }
  }
  std::sort(coarse.begin(), coarse.end(), MoreEvidence);
  std::vector<DetectedSphere> survivors;
  for (const DetectedSphere& s : coarse) {
    bool keep = true;
    for (const DetectedSphere& a : survivors) keep = keep && !Duplicates(s.circle, a.circle);
    if (keep) survivors.push_back(s);
    if (int(survivors.size()) >= options.max_spheres) break;
  }

  // Stage 2, at full resolution: a copy pixel covers [i s, (i + 1) s) here,
  // so coordinates scale directly; narrow searches, the last with the model.
  const EdgeModel& model = ProfileEdgeModel();
  std::vector<DetectedSphere> accepted;
  for (const DetectedSphere& s : survivors) {
    const Circle guess{s.circle.cx_px * scale, s.circle.cy_px * scale, s.circle.radius_px * scale};
    // The first band must reach well past the edge: the derivative's noise
    // is measured there, at least 4.5 px beyond each ray's edge.
    const double band = std::max(8.0, 1.5 * scale);
    // Room for the model's window and the smoothing, and for the circle
    // moving a few pixels between searches.
    const double reach = band + 4.0 + 4 * kSmoothingSigma + 4.0;
    const RingImages ring = SmoothRing(image, guess, guess.radius_px - reach, guess.radius_px + reach, white);
    if (ring.smooth.empty()) continue;
    const Circle local{guess.cx_px - ring.x0, guess.cy_px - ring.y0, guess.radius_px};
    auto refined = Refine(ring.search, ring.smooth, local, {band, 3.0, 2.0}, &model);
    if (!refined) continue;
    refined->circle.cx_px += ring.x0;
    refined->circle.cy_px += ring.y0;
    const double support = double(refined->edge_points) / refined->rays;
    if (support < options.min_support || refined->residual_px > options.max_residual_px) continue;
    bool keep = true;
    for (const DetectedSphere& a : accepted) keep = keep && !Duplicates(refined->circle, a.circle);
    if (keep) accepted.push_back(*refined);
  }
  std::sort(accepted.begin(), accepted.end(), MoreEvidence);
  // The best circle is what the user photographed; a further one must look
  // like a sphere beyond doubt, since textured backgrounds hold circle-like
  // blobs with fair support (measured on the noise backdrop).
  std::vector<DetectedSphere> out;
  for (const DetectedSphere& s : accepted) {
    const double support = double(s.edge_points) / s.rays;
    if (out.empty() || (support >= options.min_support_extra && s.residual_px <= options.max_residual_extra_px)) {
      out.push_back(s);
    }
  }
  return out;
}

DetectedSphere SphereFromMask(const Image& mask) {
  cv::Mat1b inside(mask.height, mask.width);
  for (int row = 0; row < mask.height; ++row)
    for (int col = 0; col < mask.width; ++col) inside(row, col) = mask.At(col, row)[0] > 0.5f ? 1 : 0;
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(inside, labels, stats, centroids, 8, CV_32S);
  int best = -1;
  for (int i = 1; i < n; ++i) {
    if (best < 0 || stats.at<int>(i, cv::CC_STAT_AREA) > stats.at<int>(best, cv::CC_STAT_AREA)) best = i;
  }
  if (best < 0 || stats.at<int>(best, cv::CC_STAT_AREA) < 30) {
    throw std::runtime_error(mask.path + ": mask marks no region (expected a disc of values > 0.5)");
  }
  // Area and centroid of the pixel centres inside: a good start for a disc.
  const double area = stats.at<int>(best, cv::CC_STAT_AREA);
  const Circle guess{centroids.at<double>(best, 0) + 0.5, centroids.at<double>(best, 1) + 0.5, std::sqrt(area / M_PI)};
  cv::Mat1f region(mask.height, mask.width);
  for (int row = 0; row < mask.height; ++row)
    for (int col = 0; col < mask.width; ++col) region(row, col) = labels.at<int>(row, col) == best ? 1.0f : 0.0f;
  const EdgeModel& model = ProfileEdgeModel();
  const cv::Mat1f smooth_region = Smooth(region);
  auto refined = Refine(smooth_region, smooth_region, guess, {std::max(3.0, 0.05 * guess.radius_px), 2.5, 2.0}, &model);
  if (!refined || double(refined->edge_points) / refined->rays < 0.5) {
    throw std::runtime_error(mask.path + ": the mask's region is not a disc");
  }
  return *refined;
}

}  // namespace ctfit
