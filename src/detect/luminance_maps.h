#pragma once
// Luminance images the sphere detector works on (internal to src/detect):
// linear and log luminance, block-averaged copies, noise levels, and the
// smoothed ring around a circle. OpenCV types; not part of the public API.

#include <map>
#include <opencv2/core.hpp>

#include "ctfit/geometry/sphere.h"
#include "ctfit/image/image.h"

namespace ctfit::detect_internal {

// The detector's smoothing (Gaussian sigma, px) before it samples profiles.
inline constexpr double kSmoothingSigma = 1.0;

double Percentile(const cv::Mat1f& m, double q);
// Luminance averaged over f x f pixel blocks of `roi` (f = 1: per pixel).
cv::Mat1f BlockLuminance(const Image& image, cv::Rect roi, int f);
// The image averaged over f x f blocks (linear RGB; non-finite pixels left
// out, as BlockLuminance does): the working copy the shading test sees.
Image BlockAverage(const Image& image, int f);
// Rec. 709 luminance per pixel of an image.
cv::Mat1f Luminance(const Image& image);
cv::Mat1b ToneMapForHough(const cv::Mat1f& small, double white);
cv::Mat1f Smooth(const cv::Mat1f& m);
double NoiseSigma(const cv::Mat1f& m);
cv::Mat1f LogLuminance(const cv::Mat1f& lum, double white);

// The mean of f x f blocks of m (partial blocks at the right and bottom
// average what they cover): copy pixel i covers [i f, (i + 1) f) of m.
cv::Mat1f BlockMean(const cv::Mat1f& m, int f);

// The image the edge search runs on (the smoothed log luminance of the
// working copy, LogLuminance then Smooth) and coarser copies of it for large
// circles: level f is the search image of the f x f block means, built at
// its first use.
class SearchLevels {
 public:
  SearchLevels(const cv::Mat1f& lum, double white);
  const cv::Mat1f& Level(int f);  // f >= 1; 1 is the working copy's own

 private:
  cv::Mat1f lum_;
  double white_;
  std::map<int, cv::Mat1f> levels_;
};

struct RingImages {
  cv::Mat1f smooth, search;
  int x0 = 0, y0 = 0;
};
RingImages SmoothRing(
    const Image& image, const Circle& c, double inner, double outer, double white);

}  // namespace ctfit::detect_internal
