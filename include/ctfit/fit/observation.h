#pragma once
// One picture of the sphere: the image, where the sphere is in it, and the
// light that lit it. A fit takes a list of these and fits one material to all.

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "ctfit/geometry/sphere.h"
#include "ctfit/image/image.h"

namespace ctfit {

struct Observation {
  std::shared_ptr<const Image> image;
  Circle sphere;
  Eigen::Vector3d light{0.0, 0.0, 1.0};      // toward the light, camera frame
  Eigen::Vector3d intensity{1.0, 1.0, 1.0};  // the light's RGB intensity Is
  std::string label;                         // for messages and the JSON (the path)
  // Where `light` came from: "given", or with a fitted light its start's
  // source ("highlight", "shading"; light_estimate.h). given_light: a
  // direction given beside a fitted one, for comparison only.
  std::string light_source = "given";
  // Optional: a user mask of the image's size, 0 where pixels must not be
  // used (a label, a support, dust); row-major, one byte per pixel.
  std::shared_ptr<const std::vector<uint8_t>> mask;
  std::optional<Eigen::Vector3d> given_light;
  // Covariance of the circle (cx, cy, r), px^2: from detection or a mask
  // (sphere_detector.h), or --circle-sigma; zero where the circle is exact.
  // The fit adds what it does to the parameters' uncertainty.
  Eigen::Matrix3d sphere_covariance = Eigen::Matrix3d::Zero();

  // Throws std::invalid_argument naming `label` if anything is unusable.
  void Check() const;
};

// The observations with each one's light replaced by lights[k] (the fitted
// lights of a FitResult, unit vectors). Where lights is shorter, the rest keep
// their own. The one place a fit's lights go back into its observations.
std::vector<Observation> ObservationsWithLights(const std::vector<Observation>& observations,
                                                const std::vector<Eigen::Vector3d>& lights);

}  // namespace ctfit
