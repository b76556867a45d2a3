// From a loaded capture and its circles to a fit's observations.
#include "ctfit/capture/capture_observations.h"

#include <stdexcept>

#include "ctfit/detect/light_estimate.h"

namespace ctfit {

std::vector<Observation> CaptureObservations(const Capture& capture,
                                             const std::vector<DetectedSphere>& circles,
                                             const ObservationOptions& options) {
  const size_t n = capture.images.size();
  if (circles.size() != n) {
    throw std::invalid_argument("CaptureObservations: " + std::to_string(circles.size()) +
                                " circles for " + std::to_string(n) + " images");
  }
  // Lights fitted from the pictures need no given directions; else one each.
  if (capture.lights.size() != n && !(options.fit_lights && capture.lights.empty())) {
    throw std::invalid_argument("CaptureObservations: " + std::to_string(capture.lights.size()) +
                                " lights for " + std::to_string(n) + " images");
  }
  std::vector<Observation> observations;
  for (size_t k = 0; k < n; ++k) {
    Observation o;
    o.image = capture.images[k];
    o.sphere = circles[k].circle;
    const double s = options.circle_sigma_px;
    o.sphere_covariance = s >= 0 ? Eigen::Matrix3d(Eigen::Matrix3d::Identity() * (s * s))
                                 : circles[k].circle_covariance;
    o.mask = capture.mask;
    if (options.fit_lights) {
      const LightEstimate start = EstimateLightDirection(*capture.images[k], circles[k].circle);
      o.light = start.direction;
      o.light_source = start.source;
      if (!capture.lights.empty()) o.given_light = capture.lights[k].normalized();
    } else {
      o.light = capture.lights[k];
    }
    if (!capture.intensities.empty()) o.intensity = capture.intensities[k];
    o.label = capture.labels[k];
    observations.push_back(std::move(o));
  }
  return observations;
}

}  // namespace ctfit
