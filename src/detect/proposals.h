#pragma once
// Circle proposals for the sphere detector (internal to src/detect): Otsu
// segmentation and Hough on the tone-mapped working copy. Coordinates in the
// copy's pixels, centres at +0.5 (ctfit's convention).

#include <opencv2/core.hpp>
#include <vector>

#include "ctfit/geometry/sphere.h"

namespace ctfit::detect_internal {

// Proposals on the 8-bit working copy `display`, radii in [min_r, max_r]
// px of the copy, from three sources each in its own order of merit and with
// its own quota: segmentation (largest regions first), Hough on a coarse
// copy (large spheres), Hough on the copy.
std::vector<Circle> Proposals(const cv::Mat1b& display, double min_r, double max_r);

// The proposals in order, without near-repeats (centre and radius within 8%
// of the radius), at most 24.
std::vector<Circle> DistinctCandidates(const std::vector<Circle>& proposals);

// The gradient Hough transform Proposals runs: OpenCV's HOUGH_GRADIENT
// method, radii estimated only for the `max_centres` strongest centres
// (Proposals: 256). Circles with radius in [lo, hi] px whose centre and shell
// have more than `votes` votes, none within `min_dist` of a better one, best
// first, in OpenCV's coordinates (pixel i's centre at i), so that tests can
// set it beside cv::HoughCircles.
std::vector<cv::Vec3f> GradientHough(const cv::Mat1b& image,
                                     int lo,
                                     int hi,
                                     double min_dist,
                                     int votes,
                                     int canny_high,
                                     size_t max_centres);

}  // namespace ctfit::detect_internal
