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

}  // namespace ctfit::detect_internal
