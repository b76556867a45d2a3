// Circle proposals (proposals.h): segmentation and Hough on the working copy.
#include "proposals.h"

#include <algorithm>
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
  const int min_dist = std::max(4, lo);
  // Accumulator threshold proportional to the smallest circumference sought:
  // a quarter of its edge pixels must vote.
  const double votes = std::max(10.0, 0.25 * 2 * M_PI * lo);
  cv::HoughCircles(image, found, cv::HOUGH_GRADIENT, 1, min_dist, 60, votes, lo, hi);
  // A nearly empty result may only mean the threshold was high for this
  // image (a dark sphere on a dark backdrop shows a short rim): then that of
  // an 8 px circle, and lower still if that finds nothing. Only then: a
  // textured image fills the accumulator at the first threshold, and at the
  // lower ones its many centres make the radius search cost seconds.
  constexpr size_t kFew = 4;
  const double low_votes = std::max(10.0, 0.25 * 2 * M_PI * std::min(lo, 8));
  if (found.size() < kFew && low_votes < votes) {
    std::vector<cv::Vec3f> more;
    cv::HoughCircles(image, more, cv::HOUGH_GRADIENT, 1, min_dist, 60, low_votes, lo, hi);
    found.insert(found.end(), more.begin(), more.end());
  }
  if (found.empty())
    cv::HoughCircles(image, found, cv::HOUGH_GRADIENT, 1, min_dist, 30, 0.5 * low_votes, lo, hi);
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
  for (double lo = min_r; lo < max_r; lo *= 2) {
    // Octaves overlap by 10%: Hough's radius is rough near a band's limits.
    const double hi = std::min(max_r, 2.2 * lo);
    const double f = std::max(1.0, lo / kBandMinRadius);
    cv::Mat1b copy = blurred;
    double fx = 1.0, fy = 1.0;
    if (f > 1.0) {
      const cv::Size size(std::max(1, int(std::round(display.cols / f))),
                          std::max(1, int(std::round(display.rows / f))));
      cv::resize(display, copy, size, 0, 0, cv::INTER_AREA);
      cv::GaussianBlur(copy, copy, cv::Size(0, 0), 1.0);
      // Copy pixel i covers [i fx, (i + 1) fx) of the display, so
      // coordinates (centres at +0.5) scale directly.
      fx = double(display.cols) / copy.cols;
      fy = double(display.rows) / copy.rows;
    }
    std::vector<Circle> band;
    for (const Circle& c : HoughProposals(copy, lo / f, hi / f))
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
