#pragma once
// A picture of what the detector found: the tone-mapped image with each
// circle, its centre, and its rank and confidence ("1: 0.83") drawn on it in
// outlined strokes.

#include <string>
#include <vector>

#include "ctfit/detect/sphere_detector.h"
#include "ctfit/image/image.h"

namespace ctfit {

// Writes the overlay to `path` (.png or .jpg) atomically.
void WriteDetectionOverlay(const std::string& path,
                           const Image& image,
                           const std::vector<DetectedSphere>& spheres);

}  // namespace ctfit
