// Luminance images for the sphere detector (luminance_maps.h): block
// averages, tone-mapped and log copies, noise level, the smoothed ring.
#include "luminance_maps.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "ctfit/image/color.h"

namespace ctfit::detect_internal {

// The q-quantile of m's values, from a strided sample (plenty for an exposure
// level).
double Percentile(const cv::Mat1f& m, double q) {
  std::vector<float> v;
  const size_t step = std::max<size_t>(1, m.total() / 200000);
  for (size_t i = 0; i < m.total(); i += step) v.push_back(m(int(i / m.cols), int(i % m.cols)));
  const size_t k = size_t(q * double(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[k];
}

// Rec. 709 luminance of the linear image, averaged over f x f blocks (partial
// blocks at the right and bottom edges average what they cover). Refinement
// works on linear values: a pixel the silhouette crosses is then the
// coverage-weighted mean of sphere and background, so the edge sits at the
// middle of the ramp; in a gamma encoding it would not. Computed straight
// from the image, since a full-resolution luminance copy of a large
// photograph costs more than detection needs. Copy pixel i covers
// [i f, (i + 1) f) of the image.
cv::Mat1f BlockLuminance(const Image& image, cv::Rect roi, int f) {
  const int w = (roi.width + f - 1) / f, h = (roi.height + f - 1) / f;
  cv::Mat1f sum = cv::Mat1f::zeros(h, w), count = cv::Mat1f::zeros(h, w);
  for (int row = roi.y; row < roi.y + roi.height; ++row) {
    float* s = sum.ptr<float>((row - roi.y) / f);
    float* n = count.ptr<float>((row - roi.y) / f);
    for (int col = roi.x; col < roi.x + roi.width; ++col) {
      const float* p = image.At(col, row);
      const float y = Rec709Luminance(p);
      if (!std::isfinite(y)) continue;
      s[(col - roi.x) / f] += y;
      n[(col - roi.x) / f] += 1.0f;
    }
  }
  return cv::Mat1f(sum / cv::max(count, 1.0f));
}

Image BlockAverage(const Image& image, int f) {
  const int w = (image.width + f - 1) / f, h = (image.height + f - 1) / f;
  Image out(w, h);
  std::vector<float> count(size_t(w) * h, 0.0f);
  for (int row = 0; row < image.height; ++row) {
    float* sum = out.At(0, row / f);
    float* n = &count[size_t(row / f) * w];
    for (int col = 0; col < image.width; ++col) {
      const float* p = image.At(col, row);
      if (!std::isfinite(Rec709Luminance(p))) continue;
      float* s = sum + 3 * (col / f);
      s[0] += p[0];
      s[1] += p[1];
      s[2] += p[2];
      n[col / f] += 1.0f;
    }
  }
  for (size_t k = 0; k < count.size(); ++k)
    for (int c = 0; c < 3; ++c) out.rgb[3 * k + c] /= std::max(count[k], 1.0f);
  out.path = image.path;
  out.source_format = image.source_format;
  out.decoded_as = image.decoded_as;
  return out;
}

cv::Mat1f Luminance(const Image& image) {
  cv::Mat1f out(image.height, image.width);
  for (int row = 0; row < image.height; ++row)
    for (int col = 0; col < image.width; ++col) out(row, col) = Rec709Luminance(image.At(col, row));
  return out;
}

// 8-bit display copy for Hough: exposure to `white`, gamma 2.2.
// Level k is where 255 v^(1/2.2) rounds to k: v in [t_k, t_(k+1)) with
// t_k = ((k - 1/2) / 255)^2.2. A table over v in 65536 steps gives the level
// at each step's start, and the thresholds the few levels within a step
// (many only near black, where the curve is steep): no power per pixel.
cv::Mat1b ToneMapForHough(const cv::Mat1f& small, double white) {
  constexpr int kSteps = 1 << 16;
  double thresholds[256];
  for (int k = 1; k <= 255; ++k) thresholds[k - 1] = std::pow((k - 0.5) / 255.0, 2.2);
  thresholds[255] = 2.0;  // beyond v = 1: the walk below stops at 255
  std::vector<uchar> start(kSteps + 1);
  for (int j = 0, k = 0; j <= kSteps; ++j) {
    while (thresholds[k] <= double(j) / kSteps) ++k;
    start[j] = uchar(k);
  }
  cv::Mat1b out(small.rows, small.cols);
  for (int r = 0; r < small.rows; ++r) {
    for (int c = 0; c < small.cols; ++c) {
      const double v = std::min(1.0, std::max(0.0, small(r, c) / white));
      int k = start[int(v * kSteps)];
      k += thresholds[k] <= v;  // one threshold per step, but for the darkest levels
      while (thresholds[k] <= v) ++k;
      out(r, c) = uchar(k);
    }
  }
  return out;
}

// Gaussian smoothing by kSmoothingSigma, edges replicated.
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
// does: 3% does both (a few tenths of a percent let the terminator win on a
// plain render).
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

cv::Mat1f BlockMean(const cv::Mat1f& m, int f) {
  const int w = (m.cols + f - 1) / f, h = (m.rows + f - 1) / f;
  cv::Mat1f sum = cv::Mat1f::zeros(h, w), count = cv::Mat1f::zeros(h, w);
  for (int row = 0; row < m.rows; ++row) {
    for (int col = 0; col < m.cols; ++col) {
      sum(row / f, col / f) += m(row, col);
      count(row / f, col / f) += 1.0f;
    }
  }
  return cv::Mat1f(sum / count);
}

SearchLevels::SearchLevels(const cv::Mat1f& lum, double white) : lum_(lum), white_(white) {}

const cv::Mat1f& SearchLevels::Level(int f) {
  auto found = levels_.find(f);
  if (found == levels_.end()) {
    const cv::Mat1f lum = f > 1 ? BlockMean(lum_, f) : lum_;
    found = levels_.emplace(f, Smooth(LogLuminance(lum, white_))).first;
  }
  return found->second;
}

// The smoothed linear and log luminance in a ring around a circle, in the
// circle's bounding box (origin x0, y0), computed only in the 64 px tiles the
// ring crosses: on a large photograph smoothing the whole image would cost
// far more than the refinement that reads the ring.
RingImages SmoothRing(
    const Image& image, const Circle& c, double inner, double outer, double white) {
  const cv::Rect whole(0, 0, image.width, image.height);
  RingImages ring;
  ring.x0 = std::max(0, int(std::floor(c.cx_px - outer)));
  ring.y0 = std::max(0, int(std::floor(c.cy_px - outer)));
  const int x1 = std::min(image.width, int(std::ceil(c.cx_px + outer)) + 1);
  const int y1 = std::min(image.height, int(std::ceil(c.cy_px + outer)) + 1);
  if (x1 <= ring.x0 || y1 <= ring.y0) return ring;
  // Left uninitialized outside the ring's tiles: the rays never sample there
  // (the caller's reach covers every sample and its bilinear neighbours), and
  // zeroing the whole box would write every pixel of a large photograph's box.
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
    padded_tiles.push_back(cv::Rect(t.x - pad, t.y - pad, t.width + 2 * pad, t.height + 2 * pad) &
                           whole);
    tile_lum.push_back(BlockLuminance(image, padded_tiles.back(), 1));
    noise.push_back(NoiseSigma(tile_lum.back()));
  }
  std::nth_element(noise.begin(), noise.begin() + noise.size() / 2, noise.end());
  const float eps =
      float(std::max(kLogOffset * white, 3.0 * (noise.empty() ? 0.0 : noise[noise.size() / 2])));
  for (size_t k = 0; k < tiles.size(); ++k) {
    const cv::Rect& t = tiles[k];
    const cv::Rect& padded = padded_tiles[k];
    const cv::Mat1f& lum = tile_lum[k];
    const cv::Rect inside(t.x - padded.x, t.y - padded.y, t.width, t.height);
    const cv::Rect target(t.x - ring.x0, t.y - ring.y0, t.width, t.height);
    cv::Mat1f blurred;
    cv::GaussianBlur(
        lum, blurred, cv::Size(0, 0), kSmoothingSigma, kSmoothingSigma, cv::BORDER_REPLICATE);
    blurred(inside).copyTo(ring.smooth(target));
    cv::Mat1f logged;
    cv::max(lum, 0.0f, logged);
    logged += eps;
    cv::log(logged, logged);
    cv::GaussianBlur(
        logged, blurred, cv::Size(0, 0), kSmoothingSigma, kSmoothingSigma, cv::BORDER_REPLICATE);
    blurred(inside).copyTo(ring.search(target));
  }
  return ring;
}

}  // namespace ctfit::detect_internal
