// Checks of an observation, and its lights replaced by a fit's (observation.h).
#include "ctfit/fit/observation.h"

#include <stdexcept>

#include "ctfit/geometry/sphere.h"

namespace ctfit {

void Observation::Check() const {
  if (!image || image->width <= 0 || image->height <= 0) {
    throw std::invalid_argument(label + ": no image");
  }
  try {
    sphere.Check();
    NormalizedDirection(light, "light");
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(label + ": " + e.what());
  }
  if (!intensity.allFinite() || (intensity.array() <= 0).any()) {
    throw std::invalid_argument(label + ": light intensity must be finite and > 0");
  }
  if (mask && mask->size() != size_t(image->width) * size_t(image->height)) {
    throw std::invalid_argument(label + ": the mask is not the image's size");
  }
}

std::vector<Observation> ObservationsWithLights(const std::vector<Observation>& observations,
                                                const std::vector<Eigen::Vector3d>& lights) {
  std::vector<Observation> out = observations;
  for (size_t k = 0; k < out.size() && k < lights.size(); ++k) out[k].light = lights[k];
  return out;
}

}  // namespace ctfit
