#pragma once
// Light directions from a mirror (chrome) sphere.
//
// A mirror reflects the light toward the camera where n is the half vector
// of l and v: h = normalize(l + v) = n, so l = 2 (n.v) n - v (the law of
// reflection). The highlight's position gives n through the circle
// (geometry/sphere.h), and so the light's direction.

#include <Eigen/Core>
#include <optional>

#include "ctfit/geometry/sphere.h"
#include "ctfit/image/image.h"

namespace ctfit {

struct Highlight {
  Eigen::Vector2d centroid_px;  // sub-pixel image position
  int pixels = 0;               // pixels in the highlight
  double peak = 0.0;            // brightest luminance, linear
};

// The sub-pixel centroid of the brightest blob inside `circle` (within 0.98 of
// its radius): pixels above the midpoint between the disc's 99th-percentile
// and peak luminance, connected to the peak, weighted by their excess over
// that level (saturated pixels count fully). Nothing if the disc is dark.
// On discs of more than 2^18 pixels the percentile is that of every k-th
// pixel (about 2^18 of them).
std::optional<Highlight> FindHighlight(const Image& image, const Circle& circle);

// l = 2 (n.v) n - v for the normal at the highlight.
Eigen::Vector3d MirrorLightDirection(const Circle& circle, const Eigen::Vector2d& highlight_px);

}  // namespace ctfit
