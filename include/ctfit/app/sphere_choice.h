#pragma once
// Which circle a command works on: --circle, a --mask, or detection.

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "ctfit/detect/sphere_detector.h"
#include "ctfit/geometry/sphere.h"
#include "ctfit/image/image.h"

namespace ctfit {

// Where the choice says what it found ("sphere detected in 3 of 3 images:
// ..."); may be empty.
using ChoiceLog = std::function<void(const std::string&)>;

struct SphereChoice {
  std::string circle;  // "CX,CY,R" or empty
  std::string mask;    // mask image or empty
  int sphere = 0;      // 1-based choice among detected spheres, 0 = best
  // The mask, where the caller has read it already (it is read here if not).
  std::shared_ptr<const Image> mask_image;
  // A detected sphere whose confidence (sphere_evidence.h) is lower is
  // refused; a given circle or mask is used whatever its confidence.
  double min_confidence = kDefaultMinConfidence;
  // Detections overlapping these circles (one for all images, or one per
  // image) are passed over before ranking: the reference sphere, when the
  // measured one is detected beside it.
  std::vector<Circle> exclude;
};

// The given circle; else the mask's; else the sphere detected in every image
// (one camera, one sphere: the median circle of the images where it was
// found), logged with how many images showed it and its confidence (the
// median over those images; for a mask, the first image's). Throws
// UsageError or FitFailure (ctfit/app/errors.h) (no sphere found, or none confident enough) with a
// hint. The result's circle_covariance is the detection's or the mask's (the
// mean over the images that showed it), zero for a given circle.
DetectedSphere ChooseSphere(const SphereChoice& choice,
                            const std::vector<std::string>& labels,
                            const std::vector<std::shared_ptr<Image>>& images,
                            const ChoiceLog& log);

// With detect_each (and no --circle or --mask): each image's own best (or
// K-th) detection, for captures where the camera or the sphere moved; else
// ChooseSphere's one circle for every image.
std::vector<DetectedSphere> ChooseSpheres(const SphereChoice& choice,
                                          const std::vector<std::string>& labels,
                                          const std::vector<std::shared_ptr<Image>>& images,
                                          const ChoiceLog& log,
                                          bool detect_each);

std::string CircleText(const Circle& c);

}  // namespace ctfit
