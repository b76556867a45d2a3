#pragma once
// A loaded capture turned into the observations a fit takes, once each
// image's circle is known.

#include <vector>

#include "ctfit/capture/capture.h"
#include "ctfit/detect/sphere_detector.h"
#include "ctfit/fit/observation.h"

namespace ctfit {

struct ObservationOptions {
  // >= 0: every circle is uncertain by this many px per coordinate, in place
  // of the detection's or mask's own covariance.
  double circle_sigma_px = -1.0;
  // Start each light from its picture (EstimateLightDirection) for a fit that
  // finds the lights; the capture's directions are then only compared.
  bool fit_lights = false;
};

// One observation per image of `capture`, on circles[k] (one per image),
// with the capture's lights, intensities and mask. Throws
// std::invalid_argument if the counts differ or lights are missing where
// they are not fitted.
std::vector<Observation> CaptureObservations(const Capture& capture,
                                             const std::vector<DetectedSphere>& circles,
                                             const ObservationOptions& options);

}  // namespace ctfit
