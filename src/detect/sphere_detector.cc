// Finding spheres (sphere_detector.h): candidates from segmentation and Hough
// on a small copy, refinement at full resolution, ranking.
#include "ctfit/detect/sphere_detector.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "ctfit/detect/circle_fit.h"
#include "ctfit/detect/edge_model.h"
#include "luminance_maps.h"
#include "radial_refine.h"

namespace ctfit {
using namespace detect_internal;
namespace {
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
    cv::morphologyEx(region,
                     region,
                     cv::MORPH_OPEN,
                     cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(3, 3)));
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
      if (mo.m00 > 0)
        out.push_back({mo.m10 / mo.m00 + 0.5, mo.m01 / mo.m00 + 0.5, std::sqrt(area / M_PI)});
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
  if (found.empty())
    cv::HoughCircles(image, found, cv::HOUGH_GRADIENT, 1, std::max(4, lo), 30, 0.5 * votes, lo, hi);
  std::vector<Circle> out;
  // OpenCV puts pixel i's centre at i, ctfit at i + 0.5.
  for (const cv::Vec3f& f : found) out.push_back({f[0] + 0.5, f[1] + 0.5, f[2]});
  return out;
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

// Stage 1, on the copy: refine every candidate, keep the supported ones,
// drop duplicates. Cheap, since the copy is small. Stage 2, at full
// resolution: a copy pixel covers [i s, (i + 1) s) there, so coordinates
// scale directly; narrow searches, the last with the model.
std::vector<DetectedSphere> RefineCandidates(const Image& image,
                                             const std::vector<Circle>& candidates,
                                             const cv::Mat1f& small_search,
                                             double white,
                                             double scale,
                                             double min_r,
                                             double max_r,
                                             const DetectOptions& options,
                                             int first_peaks) {
  std::vector<DetectedSphere> coarse;
  for (const Circle& guess : candidates) {
    auto s = Refine(
        small_search, small_search, guess, CoarseBands(guess.radius_px), nullptr, first_peaks);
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
    const RingImages ring =
        SmoothRing(image, guess, guess.radius_px - reach, guess.radius_px + reach, white);
    if (ring.smooth.empty()) continue;
    const Circle local{guess.cx_px - ring.x0, guess.cy_px - ring.y0, guess.radius_px};
    auto refined = Refine(ring.search, ring.smooth, local, {band, 3.0, 2.0}, &model, first_peaks);
    if (!refined) continue;
    refined->circle.cx_px += ring.x0;
    refined->circle.cy_px += ring.y0;
    const double support = double(refined->edge_points) / refined->rays;
    if (support < options.min_support || refined->residual_px > options.max_residual_px) continue;
    bool keep = true;
    for (const DetectedSphere& a : accepted) keep = keep && !Duplicates(refined->circle, a.circle);
    if (keep) accepted.push_back(*refined);
  }
  return accepted;
}

// The radii sought, px in the image: the options', or defaults from the
// shorter side.
struct RadiusRange {
  double min_r, max_r;
};

RadiusRange RadiusRangeFor(const Image& image, const DetectOptions& options) {
  const double shorter = std::min(image.width, image.height);
  const double min_r =
      options.min_radius_px > 0 ? options.min_radius_px : std::max(8.0, 0.02 * shorter);
  const double max_r = options.max_radius_px > 0 ? options.max_radius_px : 0.6 * shorter;
  return {min_r, max_r};
}

// Hough on a coarse copy of `display` (longer side about kCoarseSide px),
// where background texture averages out: the proposals for large spheres, in
// `display`'s pixels.
std::vector<Circle> CoarseHoughProposals(const cv::Mat1b& display, double min_r, double max_r) {
  constexpr int kCoarseSide = 160;
  std::vector<Circle> out;
  if (std::max(display.cols, display.rows) <= 1.5 * kCoarseSide) return out;
  const double f = double(std::max(display.cols, display.rows)) / kCoarseSide;
  cv::Mat1b tiny;
  cv::resize(display,
             tiny,
             cv::Size(int(std::round(display.cols / f)), int(std::round(display.rows / f))),
             0,
             0,
             cv::INTER_AREA);
  cv::GaussianBlur(tiny, tiny, cv::Size(0, 0), 1.0);
  const double lo = std::max(8.0, min_r / f);
  if (lo >= max_r / f) return out;
  for (const Circle& c : HoughProposals(tiny, lo, max_r / f)) {
    out.push_back({c.cx_px * f, c.cy_px * f, c.radius_px * f});
  }
  return out;
}

// Proposals on the tone-mapped copy from three sources, each in its own
// order of merit and with its own quota: segmentation (largest regions
// first), Hough on a coarse copy (large spheres), Hough on the copy.
std::vector<Circle> Proposals(const cv::Mat1b& display, double min_r, double max_r) {
  cv::Mat1b blurred;
  cv::GaussianBlur(display, blurred, cv::Size(0, 0), 1.0);
  std::vector<Circle> blobs = BlobCandidates(blurred, min_r, max_r);
  std::sort(blobs.begin(), blobs.end(), [](const Circle& a, const Circle& b) {
    return a.radius_px > b.radius_px;
  });
  const std::vector<Circle> coarse_hough = CoarseHoughProposals(display, min_r, max_r);
  const std::vector<Circle> fine_hough = HoughProposals(blurred, min_r, max_r);
  std::vector<Circle> proposals;
  const std::vector<Circle>* sources[] = {&blobs, &coarse_hough, &fine_hough};
  const size_t quota[] = {6, 6, 16};
  for (int k = 0; k < 3; ++k) {
    for (size_t i = 0; i < std::min(quota[k], sources[k]->size()); ++i)
      proposals.push_back((*sources[k])[i]);
  }
  return proposals;
}

// The proposals in order, without near-repeats (centre and radius within 8%
// of the radius), at most 24.
std::vector<Circle> DistinctCandidates(const std::vector<Circle>& proposals) {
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
  return candidates;
}

// The best circle is what the user photographed; a further one must look
// like a sphere beyond doubt, since textured backgrounds hold circle-like
// blobs with fair support. `ranked` is best first.
std::vector<DetectedSphere> BestAndConvincing(const std::vector<DetectedSphere>& ranked,
                                              const DetectOptions& options) {
  std::vector<DetectedSphere> out;
  for (const DetectedSphere& s : ranked) {
    const double support = double(s.edge_points) / s.rays;
    if (out.empty() ||
        (support >= options.min_support_extra && s.residual_px <= options.max_residual_extra_px)) {
      out.push_back(s);
    }
  }
  return out;
}

// The circles that pass the shading test, most confident first (ties, as
// between saturated certainties, by edge evidence).
std::vector<DetectedSphere> Confident(const Image& image,
                                      std::vector<DetectedSphere> circles,
                                      double min_confidence) {
  std::vector<DetectedSphere> out;
  for (DetectedSphere& s : circles) {
    s.confidence = SphereShadingEvidence(image, s.circle).confidence;
    if (s.confidence >= min_confidence) out.push_back(s);
  }
  std::stable_sort(out.begin(), out.end(), MoreEvidence);
  std::stable_sort(out.begin(), out.end(), [](const DetectedSphere& a, const DetectedSphere& b) {
    return a.confidence > b.confidence;
  });
  return out;
}

}  // namespace

void DetectOptions::Check() const {
  if (min_radius_px < 0 || max_radius_px < 0 ||
      (max_radius_px > 0 && max_radius_px < min_radius_px)) {
    throw std::invalid_argument("radius range [" + std::to_string(min_radius_px) + ", " +
                                std::to_string(max_radius_px) + "] px is empty or negative");
  }
  if (max_spheres < 1 || hough_max_side < 64) throw std::invalid_argument("bad detection options");
  if (!(min_confidence >= 0 && min_confidence <= 1)) {
    throw std::invalid_argument("min_confidence " + std::to_string(min_confidence) +
                                " is outside [0, 1]");
  }
}

std::optional<DetectedSphere> RefineSphere(const Image& image, const Circle& guess) {
  guess.Check();
  const EdgeModel& model = ProfileEdgeModel();
  std::vector<double> bands = CoarseBands(guess.radius_px);
  bands.push_back(2.0);
  const cv::Mat1f lum = BlockLuminance(image, cv::Rect(0, 0, image.width, image.height), 1);
  auto refined = Refine(Smooth(LogLuminance(lum, std::max(1e-6, Percentile(lum, 0.995)))),
                        Smooth(lum),
                        guess,
                        bands,
                        &model);
  if (refined) refined->confidence = SphereShadingEvidence(image, refined->circle).confidence;
  return refined;
}

std::vector<DetectedSphere> DetectSpheres(const Image& image, const DetectOptions& options) {
  options.Check();
  // The copy Hough and the first refinement run on: whole-pixel blocks, so
  // copy coordinates map to the image by one factor.
  const int factor = std::max(
      1, int(std::floor(double(std::max(image.width, image.height)) / options.hough_max_side)));
  const double scale = factor;
  const cv::Mat1f small_lum =
      BlockLuminance(image, cv::Rect(0, 0, image.width, image.height), factor);
  const double white = std::max(1e-6, Percentile(small_lum, 0.995));
  const RadiusRange radii = RadiusRangeFor(image, options);
  const double min_r_small = std::max(3.0, radii.min_r / scale);
  const double max_r_small = std::max(min_r_small + 1, radii.max_r / scale);
  const std::vector<Circle> candidates =
      DistinctCandidates(Proposals(ToneMapForHough(small_lum, white), min_r_small, max_r_small));

  const cv::Mat1f small_search = Smooth(LogLuminance(small_lum, white));
  auto refine = [&](int first_peaks) {
    return RefineCandidates(image,
                            candidates,
                            small_search,
                            white,
                            scale,
                            radii.min_r,
                            radii.max_r,
                            options,
                            first_peaks);
  };
  std::vector<DetectedSphere> accepted = Confident(image, refine(1), options.min_confidence);
  // Nothing survived: a mirror ball's reflections can outshine the little
  // rim it shows on most rays. Try again, offering the consensus fits the
  // three strongest edges per ray (only here: where the strongest edge is
  // the rim, the extra ones can only add wrong consensus).
  if (accepted.empty()) accepted = Confident(image, refine(3), options.min_confidence);
  return BestAndConvincing(accepted, options);
}

DetectedSphere SphereFromMask(const Image& mask) {
  cv::Mat1b inside(mask.height, mask.width);
  for (int row = 0; row < mask.height; ++row)
    for (int col = 0; col < mask.width; ++col)
      inside(row, col) = mask.At(col, row)[0] > 0.5f ? 1 : 0;
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(inside, labels, stats, centroids, 8, CV_32S);
  int best = -1;
  for (int i = 1; i < n; ++i) {
    if (best < 0 || stats.at<int>(i, cv::CC_STAT_AREA) > stats.at<int>(best, cv::CC_STAT_AREA))
      best = i;
  }
  if (best < 0 || stats.at<int>(best, cv::CC_STAT_AREA) < 30) {
    throw std::runtime_error(mask.path +
                             ": mask marks no region (expected a disc of values > 0.5)");
  }
  // Area and centroid of the pixel centres inside: a good start for a disc.
  const double area = stats.at<int>(best, cv::CC_STAT_AREA);
  const Circle guess{centroids.at<double>(best, 0) + 0.5,
                     centroids.at<double>(best, 1) + 0.5,
                     std::sqrt(area / M_PI)};
  cv::Mat1f region(mask.height, mask.width);
  for (int row = 0; row < mask.height; ++row)
    for (int col = 0; col < mask.width; ++col)
      region(row, col) = labels.at<int>(row, col) == best ? 1.0f : 0.0f;
  const EdgeModel& model = ProfileEdgeModel();
  const cv::Mat1f smooth_region = Smooth(region);
  auto refined = Refine(smooth_region,
                        smooth_region,
                        guess,
                        {std::max(3.0, 0.05 * guess.radius_px), 2.5, 2.0},
                        &model);
  if (!refined || double(refined->edge_points) / refined->rays < 0.5) {
    throw std::runtime_error(mask.path + ": the mask's region is not a disc");
  }
  return *refined;
}

}  // namespace ctfit
