// Finding spheres (sphere_detector.h): candidates from segmentation and Hough
// on a small copy, refinement at full resolution, ranking.
#include "ctfit/detect/sphere_detector.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "ctfit/detect/circle_fit.h"
#include "ctfit/detect/edge_model.h"
#include "ctfit/detect/light_estimate.h"
#include "luminance_maps.h"
#include "proposals.h"
#include "radial_refine.h"
#include "rim_under_light.h"

namespace ctfit {
using namespace detect_internal;
namespace {
// Adds the wall-clock time since the previous lap to a phase's total.
class Stopwatch {
 public:
  void Lap(double* seconds) {
    const auto now = std::chrono::steady_clock::now();
    *seconds += std::chrono::duration<double>(now - last_).count();
    last_ = now;
  }

 private:
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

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

// Share of DetectOptions::min_confidence a candidate must reach on the
// working copy to be refined at full resolution.
constexpr double kPrefilterShare = 0.5;

// Share of DetectOptions::min_support the copy's first, widest search must
// reach for its narrower ones to run.
constexpr double kFirstSupportShare = 0.5;

// Stage 1, on the copy: refine every candidate, keep the supported ones,
// group duplicates. Cheap, since the copy is small. `scale` is the copy's
// factor; [min_r, max_r] the radii sought in the image.
// Each group is a circle and, after it, at most kFallbacks duplicates it
// displaced with less edge evidence: tried at full resolution only if it
// fails there. On a noisy black backdrop a circle of noise edges around a
// half-lit sphere can gather more evidence on the copy than the sphere it
// encloses, and then fail.
constexpr size_t kFallbacks = 2;

std::vector<std::vector<DetectedSphere>> CopySurvivors(const std::vector<Circle>& candidates,
                                                       SearchLevels& levels,
                                                       double scale,
                                                       double min_r,
                                                       double max_r,
                                                       const DetectOptions& options,
                                                       int first_peaks) {
  // At factor 1 the copy is the image, and the edge model at full
  // resolution can still halve the scatter of a dim rim (the UW chrome
  // ball's, 1.1 px to 0.4). At larger factors a copy pixel spans several
  // image pixels, and a circle scattered by more than max_residual_px of
  // them is beyond the model's reach (measured: spheres at factors 2-12 show
  // at most 0.32 copy px; every circle above 0.85 failed at full resolution).
  const double max_copy_residual = (scale > 1 ? 1.0 : 2.0) * options.max_residual_px;
  std::vector<DetectedSphere> coarse;
  for (const Circle& guess : candidates) {
    auto s = RefineOnLevels(levels, guess, first_peaks, kFirstSupportShare * options.min_support);
    if (!s) continue;
    const double support = double(s->edge_points) / s->rays;
    // Loose here: the copy only has to bring the search within reach of
    // the full-resolution refinement, which applies the real limits.
    if (support >= options.min_support && s->residual_px <= max_copy_residual &&
        s->circle.radius_px * scale >= 0.8 * min_r && s->circle.radius_px * scale <= 1.2 * max_r) {
      coarse.push_back(*s);
    }
  }
  std::sort(coarse.begin(), coarse.end(), MoreEvidence);
  std::vector<std::vector<DetectedSphere>> groups;
  for (const DetectedSphere& s : coarse) {
    auto group = std::find_if(groups.begin(), groups.end(), [&](const auto& g) {
      return Duplicates(s.circle, g.front().circle);
    });
    if (group == groups.end()) {
      if (int(groups.size()) < options.max_spheres) groups.push_back({s});
    } else if (group->size() <= kFallbacks) {
      group->push_back(s);
    }
  }
  return groups;
}

// A sphere's rim placed again under the light of its own shading
// (PlaceUnderLight), the light taken anew from the refined circle's normals
// (the guess's may be a degree or two off). `search` and `smooth` cover the
// image from (x0, y0); `noise` is the refinement's. Only the circle and its
// covariance change (docs/conventions.md, Detection).
void PlaceRimUnderLight(const Image& image,
                        const cv::Mat1f& search,
                        const cv::Mat1f& smooth,
                        int x0,
                        int y0,
                        double noise,
                        DetectedSphere* sphere) {
  const std::optional<LambertShading> shading = ShadingLambert(image, sphere->circle);
  if (!shading) return;
  // `search` and `smooth`'s coordinates from the image's, and back.
  const auto local = [&](const Circle& c) {
    return Circle{c.cx_px - x0, c.cy_px - y0, c.radius_px};
  };
  const auto in_image = [&](const Circle& c) {
    return Circle{c.cx_px + x0, c.cy_px + y0, c.radius_px};
  };
  // Where two placements disagree, the one whose normals the shading
  // clearly supports better (kMinShadingPreferenceZ) on one set of pixels.
  const auto better = [&](const Circle& a, const Circle& b) {
    const auto compared = CompareLambertFits(image, in_image(a), in_image(b), shading->direction);
    return compared && compared->z < -kMinShadingPreferenceZ;
  };
  const auto placed =
      PlaceUnderLight(search, smooth, local(sphere->circle), *shading, noise, better);
  if (!placed) return;
  sphere->circle = in_image(placed->circle);
  // The wider of the refinement's covariance and the placement's (by trace:
  // either is a covariance, an element-wise maximum need not be).
  if (placed->circle_covariance.trace() > sphere->circle_covariance.trace())
    sphere->circle_covariance = placed->circle_covariance;
}

// Stage 2 for one circle of the copy: at full resolution, narrow searches,
// the last with the model; nothing unless it passes the support and
// residual limits.
std::optional<DetectedSphere> RefineAtFullResolution(const Image& image,
                                                     const DetectedSphere& s,
                                                     double white,
                                                     double scale,
                                                     const DetectOptions& options,
                                                     int first_peaks) {
  const Circle guess{s.circle.cx_px * scale, s.circle.cy_px * scale, s.circle.radius_px * scale};
  // The first band must reach well past the edge: the derivative's noise
  // is measured there, at least 4.5 px beyond each ray's edge.
  const double band = std::max(8.0, 1.5 * scale);
  // Room for the model's window and the smoothing, and for the circle
  // moving a few pixels between searches.
  const double reach = band + 4.0 + 4 * kSmoothingSigma + 4.0;
  const RingImages ring =
      SmoothRing(image, guess, guess.radius_px - reach, guess.radius_px + reach, white);
  if (ring.smooth.empty()) return std::nullopt;
  const Circle local{guess.cx_px - ring.x0, guess.cy_px - ring.y0, guess.radius_px};
  // The light from the shading on the guess's normals (good to a few
  // degrees with the circle a pixel off): where it leaves the rim unlit,
  // the terminator's edges are told from the rim's (OnTerminator).
  const std::optional<Eigen::Vector3d> light = ShadingLightDirection(image, guess);
  double noise = 0.0;
  auto refined = Refine(ring.search,
                        ring.smooth,
                        local,
                        {band, 3.0, 2.0},
                        &ProfileEdgeModel(),
                        first_peaks,
                        0.0,
                        light ? &*light : nullptr,
                        &noise);
  if (!refined) return std::nullopt;
  const double support = double(refined->edge_points) / refined->rays;
  if (support < options.min_support || refined->residual_px > options.max_residual_px ||
      (support < options.min_clean_support && refined->residual_px > options.max_weak_residual_px))
    return std::nullopt;
  refined->circle.cx_px += ring.x0;
  refined->circle.cy_px += ring.y0;
  if (light)
    PlaceRimUnderLight(image, ring.search, ring.smooth, ring.x0, ring.y0, noise, &*refined);
  return refined;
}

// Stage 1 (CopySurvivors), the shading test on the copy, then stage 2, at
// full resolution: a copy pixel covers [i s, (i + 1) s) there, so
// coordinates scale directly; narrow searches, the last with the model.
std::vector<DetectedSphere> RefineCandidates(const Image& image,
                                             const Image& working,
                                             const std::vector<Circle>& candidates,
                                             SearchLevels& levels,
                                             double white,
                                             double scale,
                                             double min_r,
                                             double max_r,
                                             const DetectOptions& options,
                                             int first_peaks,
                                             DetectTimings* timings) {
  Stopwatch clock;
  std::vector<std::vector<DetectedSphere>> groups =
      CopySurvivors(candidates, levels, scale, min_r, max_r, options, first_peaks);
  clock.Lap(&timings->coarse_s);
  // The shading test on the working copy first: in a photograph without a
  // sphere most candidates fail it by far, and each would cost a refinement
  // at full resolution. Against half the threshold, since the copy's circle
  // is only good to about a copy pixel; the refined circle is judged on the
  // image itself (Confident).
  if (options.min_confidence > 0) {
    const auto hopeless = [&](const DetectedSphere& s) {
      return SphereShadingEvidence(working, s.circle).confidence <
             kPrefilterShare * options.min_confidence;
    };
    for (auto& group : groups)
      group.erase(std::remove_if(group.begin(), group.end(), hopeless), group.end());
  }
  clock.Lap(&timings->shading_s);
  std::vector<DetectedSphere> accepted;
  for (const auto& group : groups) {
    for (const DetectedSphere& s : group) {
      const auto refined = RefineAtFullResolution(image, s, white, scale, options, first_peaks);
      if (!refined) continue;
      // A fallback must show a clean rim, as a further sphere must: a
      // textured photograph's circles nest too (a galaxy in the Hubble
      // deep field, 0.88 px residual, passed once tried).
      if (&s != &group.front() && refined->residual_px > options.max_residual_extra_px) continue;
      bool keep = true;
      for (const DetectedSphere& a : accepted)
        keep = keep && !Duplicates(refined->circle, a.circle);
      if (keep) accepted.push_back(*refined);
      break;
    }
  }
  clock.Lap(&timings->refine_s);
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

// The best circle is what the user photographed; a further one must look
// like a sphere beyond doubt, by its rim or by its shading, since textured
// backgrounds hold circle-like blobs with fair support. `ranked` is best
// first, with confidences.
std::vector<DetectedSphere> BestAndConvincing(const std::vector<DetectedSphere>& ranked,
                                              const DetectOptions& options) {
  std::vector<DetectedSphere> out;
  for (const DetectedSphere& s : ranked) {
    const double support = double(s.edge_points) / s.rays;
    const bool clean_rim =
        support >= options.min_support_extra && s.residual_px <= options.max_residual_extra_px;
    if (out.empty() || clean_rim || s.confidence >= options.min_confidence_extra) {
      out.push_back(s);
    }
  }
  return out;
}

// In one picture, two circles that overlap deeply are one sphere found
// twice, or a sphere and a circle straddling part of it and the backdrop
// (through an arc of its terminator, highlight or rim): of each such pair
// the one with less evidence goes, judged by both tests at once (its
// confidence times its rim's support and tightness), since such a circle can
// pass the shading test about as well as the sphere it lies on. Spheres that
// touch, or nearly, are two: the overlap must reach kOverlapDepthShare of the
// smaller radius, at least kOverlapDepthPx, past the circles' rims.
constexpr double kOverlapDepthShare = 0.25;
constexpr double kOverlapDepthPx = 2.0;

bool OverlapDeeply(const Circle& a, const Circle& b) {
  const double depth =
      std::max(kOverlapDepthPx, kOverlapDepthShare * std::min(a.radius_px, b.radius_px));
  return std::hypot(a.cx_px - b.cx_px, a.cy_px - b.cy_px) < a.radius_px + b.radius_px - depth;
}

std::vector<DetectedSphere> WithoutOverlaps(std::vector<DetectedSphere> circles) {
  // Support (the share of rays), not the count of edge points, which grows
  // with the radius and would favour a large false circle over a small sphere.
  const auto weight = [](const DetectedSphere& s) {
    return s.confidence * s.edge_points / std::max(1, s.rays) / (1.0 + s.residual_px);
  };
  std::stable_sort(
      circles.begin(), circles.end(), [&](const DetectedSphere& a, const DetectedSphere& b) {
        return weight(a) > weight(b);
      });
  std::vector<DetectedSphere> kept;
  for (const DetectedSphere& s : circles) {
    bool clear = true;
    for (const DetectedSphere& k : kept) clear = clear && !OverlapDeeply(s.circle, k.circle);
    if (clear) kept.push_back(s);
  }
  return kept;
}

// The circles that pass the shading test, most confident first (ties, as
// between saturated certainties, by edge evidence).
std::vector<DetectedSphere> Confident(const Image& image,
                                      std::vector<DetectedSphere> circles,
                                      double min_confidence,
                                      DetectTimings* timings) {
  Stopwatch clock;
  std::vector<DetectedSphere> out;
  for (DetectedSphere& s : circles) {
    s.confidence = SphereShadingEvidence(image, s.circle).confidence;
    if (s.confidence >= min_confidence) out.push_back(s);
  }
  clock.Lap(&timings->shading_s);
  out = WithoutOverlaps(std::move(out));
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
  if (!(min_confidence_extra >= 0 && min_confidence_extra <= 1))
    throw std::invalid_argument("bad detection options");
  if (!(min_clean_support >= 0 && min_clean_support <= 1)) {
    throw std::invalid_argument("min_clean_support " + std::to_string(min_clean_support) +
                                " is outside [0, 1]");
  }
  if (!(max_weak_residual_px >= 0)) {
    throw std::invalid_argument("max_weak_residual_px " + std::to_string(max_weak_residual_px) +
                                " is negative");
  }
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
  const std::optional<Eigen::Vector3d> light = ShadingLightDirection(image, guess);
  const cv::Mat1f search = Smooth(LogLuminance(lum, std::max(1e-6, Percentile(lum, 0.995))));
  const cv::Mat1f smooth = Smooth(lum);
  double noise = 0.0;
  auto refined =
      Refine(search, smooth, guess, bands, &model, 1, 0.0, light ? &*light : nullptr, &noise);
  if (refined && light) PlaceRimUnderLight(image, search, smooth, 0, 0, noise, &*refined);
  if (refined) refined->confidence = SphereShadingEvidence(image, refined->circle).confidence;
  return refined;
}

std::vector<DetectedSphere> DetectSpheres(const Image& image,
                                          const DetectOptions& options,
                                          DetectTimings* timings) {
  options.Check();
  DetectTimings unused;
  DetectTimings* t = timings ? timings : &unused;
  *t = {};
  Stopwatch clock;
  ProfileEdgeModel();
  clock.Lap(&t->tables_s);
  // The copy Hough and the first refinement run on: whole-pixel blocks, so
  // copy coordinates map to the image by one factor.
  const int factor = std::max(
      1, int(std::floor(double(std::max(image.width, image.height)) / options.hough_max_side)));
  const double scale = factor;
  // At factor 1 the image itself is the working copy.
  const Image averaged = factor > 1 ? BlockAverage(image, factor) : Image();
  const Image& working = factor > 1 ? averaged : image;
  const cv::Mat1f small_lum = Luminance(working);
  const double white = std::max(1e-6, Percentile(small_lum, 0.995));
  const RadiusRange radii = RadiusRangeFor(image, options);
  const double min_r_small = std::max(3.0, radii.min_r / scale);
  const double max_r_small = std::max(min_r_small + 1, radii.max_r / scale);
  const std::vector<Circle> candidates =
      DistinctCandidates(Proposals(ToneMapForHough(small_lum, white), min_r_small, max_r_small));
  SearchLevels levels(small_lum, white);
  clock.Lap(&t->proposals_s);
  auto refine = [&](const std::vector<Circle>& candidates, int first_peaks) {
    return RefineCandidates(image,
                            working,
                            candidates,
                            levels,
                            white,
                            scale,
                            radii.min_r,
                            radii.max_r,
                            options,
                            first_peaks,
                            t);
  };
  std::vector<DetectedSphere> accepted =
      Confident(image, refine(candidates, 1), options.min_confidence, t);
  // Nothing survived: a mirror ball's reflections can outshine the little
  // rim it shows on most rays. Try again, offering the consensus fits the
  // three strongest edges per ray (only here: where the strongest edge is
  // the rim, the extra ones can only add wrong consensus), for the
  // candidates whose disc already passes half the shading test on the
  // working copy (a mirror ball's dark disc and compact highlight do; the
  // many circles of a textured photograph do not, and would cost a second
  // round of refinements).
  if (accepted.empty()) {
    Stopwatch retry_clock;
    std::vector<Circle> retry;
    for (const Circle& c : candidates) {
      if (options.min_confidence <= 0 || SphereShadingEvidence(working, c).confidence >=
                                             kPrefilterShare * options.min_confidence) {
        retry.push_back(c);
      }
    }
    retry_clock.Lap(&t->shading_s);
    if (!retry.empty()) accepted = Confident(image, refine(retry, 3), options.min_confidence, t);
  }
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
