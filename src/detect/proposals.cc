// Circle proposals (proposals.h): segmentation and Hough on the working copy.
#include "proposals.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace ctfit::detect_internal {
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
      // The enclosing circle's radius is at least half the points' extent
      // along either axis: most regions of a textured image fail the tests
      // below on that alone.
      const cv::Rect box = cv::boundingRect(contour);
      const double least = 0.5 * (std::max(box.width, box.height) - 1);
      if (least > 1.3 * max_r || area < 0.3 * M_PI * least * least) continue;
      // Of the convex hull, which has the same enclosing circle: OpenCV's
      // search is slow on the long, ragged contours of texture.
      std::vector<cv::Point> hull;
      cv::convexHull(contour, hull);
      cv::Point2f centre;
      float enclosing = 0;
      cv::minEnclosingCircle(hull, centre, enclosing);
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

// Circle Hough transform on image gradients, the method of OpenCV's
// HOUGH_GRADIENT (H. K. Yuen et al., "Comparative study of Hough transform
// methods for circle finding", Image and Vision Computing 8(1), 1990) with
// its details (Sobel, Canny, fixed-point voting, 1 px radius shells), but
// examining only the kMaxCentres strongest centres: OpenCV estimates a radius
// for every local maximum above the threshold, which on a textured
// photograph means thousands, each scanning its box of edge pixels, while
// Proposals keeps a few dozen circles in all. Coordinates here are OpenCV's
// (pixel i's centre at i).
constexpr int kMaxCentres = 256;

// Canny's upper threshold on the 8-bit copies (its lower one is half).
constexpr int kCannyHigh = 60;

// Edge pixels (Canny on 3x3 Sobel gradients, thresholds high / 2 and high)
// and their unit gradients in 1/1024 px.
struct GradientEdges {
  cv::Mat1b mask;  // 1 on an edge pixel
  std::vector<cv::Point> points, steps;
};

GradientEdges FindGradientEdges(const cv::Mat1b& image, int canny_high) {
  cv::Mat1s dx, dy;
  cv::Sobel(image, dx, CV_16S, 1, 0, 3, 1, 0, cv::BORDER_REPLICATE);
  cv::Sobel(image, dy, CV_16S, 0, 1, 3, 1, 0, cv::BORDER_REPLICATE);
  cv::Mat1b canny;
  cv::Canny(dx, dy, canny, std::max(1, canny_high / 2), canny_high, false);
  GradientEdges e;
  e.mask = cv::Mat1b::zeros(image.size());
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) {
      const float vx = dx(y, x), vy = dy(y, x);
      const float mag = std::sqrt(vx * vx + vy * vy);
      if (!canny(y, x) || mag < 1.0f) continue;
      e.mask(y, x) = 1;
      e.points.emplace_back(x, y);
      e.steps.emplace_back(cvRound(vx * 1024 / mag), cvRound(vy * 1024 / mag));
    }
  }
  return e;
}

// Each edge pixel's votes for the centres along its gradient, both ways, at
// radii lo..hi px. Cell (x, y) gathers centres in [x, x + 1) x [y, y + 1);
// the accumulator has a border of two cells right and below, as OpenCV's.
cv::Mat1i CentreVotes(const GradientEdges& e, int lo, int hi) {
  cv::Mat1i votes = cv::Mat1i::zeros(e.mask.rows + 2, e.mask.cols + 2);
  for (size_t k = 0; k < e.points.size(); ++k) {
    for (const int sign : {1, -1}) {
      const int sx = sign * e.steps[k].x, sy = sign * e.steps[k].y;
      int x1 = e.points[k].x * 1024 + lo * sx, y1 = e.points[k].y * 1024 + lo * sy;
      for (int r = lo; r <= hi; ++r, x1 += sx, y1 += sy) {
        const int x2 = x1 >> 10, y2 = y1 >> 10;
        if (unsigned(x2) >= unsigned(e.mask.cols) || unsigned(y2) >= unsigned(e.mask.rows)) break;
        ++votes(y2, x2);
      }
    }
  }
  return votes;
}

// The local maxima of `votes` above `threshold`, most votes first (ties in
// raster order), at most `max_centres`.
std::vector<cv::Point> StrongCentres(const cv::Mat1i& votes, int threshold, size_t max_centres) {
  std::vector<std::pair<int, int>> found;  // (-votes, raster index)
  for (int y = 1; y + 1 < votes.rows; ++y) {
    for (int x = 1; x + 1 < votes.cols; ++x) {
      const int v = votes(y, x);
      if (v > threshold && v > votes(y, x - 1) && v >= votes(y, x + 1) && v > votes(y - 1, x) &&
          v >= votes(y + 1, x))
        found.push_back({-v, y * votes.cols + x});
    }
  }
  const size_t n = std::min(found.size(), max_centres);
  std::partial_sort(found.begin(), found.begin() + n, found.end());
  std::vector<cv::Point> centres;
  for (size_t i = 0; i < n; ++i)
    centres.emplace_back(found[i].second % votes.cols, found[i].second / votes.cols);
  return centres;
}

// The radius in [lo, hi] around `centre` with the most edge pixels per unit
// radius in a 1 px shell, and that count (OpenCV's estimate, in tenths of a
// pixel).
std::pair<float, int> BestRadius(const GradientEdges& e, cv::Point2f centre, int lo, int hi) {
  constexpr int kBinsPerPx = 10;
  std::vector<int> bins(std::max(1, cvRound((hi - lo) * kBinsPerPx)), 0);
  const int n = int(bins.size());
  const float lo2 = float(lo) * lo, hi2 = float(hi) * hi;
  const int x0 = std::max(int(centre.x - (hi + 1)), 0);
  const int x1 = std::min(int(centre.x + (hi + 1)), e.mask.cols);
  const int y0 = std::max(int(centre.y - (hi + 1)), 0);
  const int y1 = std::min(int(centre.y + (hi + 1)), e.mask.rows);
  for (int y = y0; y < y1; ++y) {
    const uchar* row = e.mask.ptr<uchar>(y);
    const float dy2 = (centre.y - y) * (centre.y - y);
    if (dy2 > hi2) continue;
    // Only the row's stretches that can lie in the annulus are read (a
    // pixel's margin each way; the test below decides): its inner disc and
    // corners hold half the box's pixels.
    const float outer = std::sqrt(hi2 - dy2) + 1, inner = std::sqrt(std::max(0.0f, lo2 - dy2)) - 1;
    const int a = std::max(x0, int(std::floor(centre.x - outer)));
    const int d = std::min(x1, int(std::ceil(centre.x + outer)) + 1);
    const int b = inner > 0 ? std::min(d, int(std::ceil(centre.x - inner))) : d;
    const int c = inner > 0 ? std::max(b, int(std::floor(centre.x + inner)) + 1) : d;
    for (const auto& [from, to] : {std::pair{a, b}, std::pair{c, d}}) {
      for (int x = from; x < to; ++x) {
        const float d2 = (centre.x - x) * (centre.x - x) + dy2;
        if (!row[x] || d2 < lo2 || d2 > hi2) continue;
        ++bins[std::clamp(cvRound((std::sqrt(d2) - lo) * kBinsPerPx), 0, n - 1)];
      }
    }
  }
  float best_r = 0;
  int best_count = 0;
  for (int j = n - 1; j > 0; --j) {
    if (!bins[j]) continue;
    const int top = j;
    int count = 0;
    for (; j > top - kBinsPerPx && j >= 0; --j) count += bins[j];
    const float r = (top + j) / 2.0f / kBinsPerPx + lo;
    if (count * best_r >= best_count * r || (best_r < FLT_EPSILON && count >= best_count)) {
      best_r = r;
      best_count = count;
    }
  }
  return {best_r, best_count};
}

// The circles whose centre has more than `threshold` votes and whose radius
// shell as many edge pixels, most edge pixels first, none within min_dist of
// a better one's centre.
std::vector<cv::Vec3f> GradientHoughCircles(const GradientEdges& e,
                                            const cv::Mat1i& votes,
                                            int lo,
                                            int hi,
                                            double min_dist,
                                            int threshold,
                                            size_t max_centres = kMaxCentres) {
  struct Found {
    cv::Vec3f c;
    int count;
  };
  std::vector<Found> found;
  for (const cv::Point& p : StrongCentres(votes, threshold, max_centres)) {
    const cv::Point2f centre(p.x + 0.5f, p.y + 0.5f);
    const auto [r, count] = BestRadius(e, centre, lo, hi);
    if (count > threshold) found.push_back({{centre.x, centre.y, r}, count});
  }
  std::sort(found.begin(), found.end(), [](const Found& a, const Found& b) {
    if (a.count != b.count) return a.count > b.count;
    if (a.c[2] != b.c[2]) return a.c[2] > b.c[2];
    return a.c[0] != b.c[0] ? a.c[0] < b.c[0] : a.c[1] < b.c[1];
  });
  std::vector<cv::Vec3f> out;
  for (const Found& f : found) {
    bool apart = true;
    for (const cv::Vec3f& o : out)
      apart = apart && std::hypot(f.c[0] - o[0], f.c[1] - o[1]) >= min_dist;
    if (apart) out.push_back(f.c);
  }
  return out;
}

// Hough's circles in vote order, in ctfit's pixel convention.
std::vector<Circle> HoughProposals(const GradientEdges& edges,
                                   const cv::Mat1b& image,
                                   double min_r,
                                   double max_r) {
  const int lo = int(std::floor(min_r)), hi = std::max(int(std::ceil(max_r)), lo + 2);
  const int min_dist = std::max(4, lo);
  // Accumulator threshold proportional to the smallest circumference sought:
  // a quarter of its edge pixels must vote.
  const double votes = std::max(10.0, 0.25 * 2 * M_PI * lo);
  const cv::Mat1i accumulator = CentreVotes(edges, lo, hi);
  std::vector<cv::Vec3f> found =
      GradientHoughCircles(edges, accumulator, lo, hi, min_dist, cvRound(votes));
  // A nearly empty result may only mean the threshold was high for this
  // image (a dark sphere on a dark backdrop shows a short rim): then that of
  // an 8 px circle, and lower still, with Canny's thresholds halved, if that
  // finds nothing.
  constexpr size_t kFew = 4;
  const double low_votes = std::max(10.0, 0.25 * 2 * M_PI * std::min(lo, 8));
  if (found.size() < kFew && low_votes < votes) {
    const std::vector<cv::Vec3f> more =
        GradientHoughCircles(edges, accumulator, lo, hi, min_dist, cvRound(low_votes));
    found.insert(found.end(), more.begin(), more.end());
  }
  if (found.empty()) {
    const GradientEdges weak = FindGradientEdges(image, kCannyHigh / 2);
    found = GradientHoughCircles(
        weak, CentreVotes(weak, lo, hi), lo, hi, min_dist, cvRound(0.5 * low_votes));
  }
  std::vector<Circle> out;
  // OpenCV puts pixel i's centre at i, ctfit at i + 0.5.
  for (const cv::Vec3f& f : found) out.push_back({f[0] + 0.5, f[1] + 0.5, f[2]});
  return out;
}

// Hough per octave of radius, each octave on a copy of `display` shrunk so
// that its smallest radius is about kBandMinRadius px: OpenCV's gradient
// Hough costs about (edge pixels) x (radii sought) to vote and (centres above
// threshold) x (edge pixels) to estimate radii, and all of these fall with
// the copy's scale; texture finer than the octave's circles averages out
// instead of voting. A copy pixel is then at most 1/24 of the radius, well
// within the first refinement's reach (CoarseBands: 15%); at 16 the UW
// chrome ball's proposals were too rough. Returns each octave's circles in
// vote order, in `display`'s pixels, smallest radii first.
constexpr double kBandMinRadius = 24.0;

std::vector<std::vector<Circle>> BandedHoughProposals(const cv::Mat1b& display,
                                                      const cv::Mat1b& blurred,
                                                      double min_r,
                                                      double max_r) {
  std::vector<std::vector<Circle>> bands;
  // The octaves searched on `blurred` itself share its edges.
  GradientEdges blurred_edges;
  for (double lo = min_r; lo < max_r; lo *= 2) {
    // Octaves overlap by 10%: Hough's radius is rough near a band's limits.
    const double hi = std::min(max_r, 2.2 * lo);
    const double f = std::max(1.0, lo / kBandMinRadius);
    cv::Mat1b copy = blurred;
    double fx = 1.0, fy = 1.0;
    GradientEdges copy_edges;
    if (f > 1.0) {
      const cv::Size size(std::max(1, int(std::round(display.cols / f))),
                          std::max(1, int(std::round(display.rows / f))));
      cv::resize(display, copy, size, 0, 0, cv::INTER_AREA);
      cv::GaussianBlur(copy, copy, cv::Size(0, 0), 1.0);
      // Copy pixel i covers [i fx, (i + 1) fx) of the display, so
      // coordinates (centres at +0.5) scale directly.
      fx = double(display.cols) / copy.cols;
      fy = double(display.rows) / copy.rows;
      copy_edges = FindGradientEdges(copy, kCannyHigh);
    } else if (blurred_edges.mask.empty()) {
      blurred_edges = FindGradientEdges(blurred, kCannyHigh);
    }
    const GradientEdges& edges = f > 1.0 ? copy_edges : blurred_edges;
    std::vector<Circle> band;
    for (const Circle& c : HoughProposals(edges, copy, lo / f, hi / f))
      band.push_back({c.cx_px * fx, c.cy_px * fy, c.radius_px * 0.5 * (fx + fy)});
    bands.push_back(band);
  }
  return bands;
}

}  // namespace

std::vector<Circle> Proposals(const cv::Mat1b& display, double min_r, double max_r) {
  cv::Mat1b blurred;
  cv::GaussianBlur(display, blurred, cv::Size(0, 0), 1.0);
  std::vector<Circle> proposals = BlobCandidates(blurred, min_r, max_r);
  std::sort(proposals.begin(), proposals.end(), [](const Circle& a, const Circle& b) {
    return a.radius_px > b.radius_px;
  });
  constexpr size_t kBlobQuota = 6, kHoughQuota = 22;
  if (proposals.size() > kBlobQuota) proposals.resize(kBlobQuota);
  // Hough's, taking each octave's best in turn, so that no octave's texture
  // crowds out another's sphere.
  const std::vector<std::vector<Circle>> bands =
      BandedHoughProposals(display, blurred, min_r, max_r);
  size_t taken = 0;
  for (size_t rank = 0; taken < kHoughQuota; ++rank) {
    bool any = false;
    for (const std::vector<Circle>& band : bands) {
      if (rank >= band.size() || taken >= kHoughQuota) continue;
      proposals.push_back(band[rank]);
      any = true;
      ++taken;
    }
    if (!any) break;
  }
  return proposals;
}

std::vector<cv::Vec3f> GradientHough(const cv::Mat1b& image,
                                     int lo,
                                     int hi,
                                     double min_dist,
                                     int votes,
                                     int canny_high,
                                     size_t max_centres) {
  const GradientEdges edges = FindGradientEdges(image, canny_high);
  return GradientHoughCircles(
      edges, CentreVotes(edges, lo, hi), lo, hi, min_dist, votes, max_centres);
}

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

}  // namespace ctfit::detect_internal
