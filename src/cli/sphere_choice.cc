// The circle a command works on: given, from a mask's boundary, or detected
// (one circle for all images, or each image's own).
#include "sphere_choice.h"

#include <algorithm>
#include <cstdio>

#include "cli_common.h"
#include "ctfit/detect/sphere_detector.h"
#include "ctfit/image/image_io.h"
#include "ctfit/util/parse.h"

namespace ctfit::cli {

std::string CircleText(const Circle& c) {
  char text[96];
  std::snprintf(text, sizeof(text), "(%.2f, %.2f) r %.2f px", c.cx_px, c.cy_px, c.radius_px);
  return text;
}

DetectedSphere ChooseSphere(const SphereChoice& choice,
                            const std::vector<std::string>& labels,
                            const std::vector<std::shared_ptr<Image>>& images,
                            const std::string& command) {
  if (!choice.circle.empty()) {
    const auto v = ParseNumbers(choice.circle, 3, "--circle");
    DetectedSphere given;
    given.circle = {v[0], v[1], v[2]};
    try {
      given.circle.Check();
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string("--circle: ") + e.what());
    }
    return given;
  }
  if (!choice.mask.empty()) {
    const DetectedSphere s =
        SphereFromMask(choice.mask_image ? *choice.mask_image : ReadMaskImage(choice.mask));
    Log(command, "sphere from mask " + choice.mask + ": " + CircleText(s.circle));
    return s;
  }
  std::vector<double> cx, cy, r;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  size_t most = 0;
  for (size_t k = 0; k < images.size(); ++k) {
    const auto found = DetectSpheres(*images[k]);
    most = std::max(most, found.size());
    if (found.empty() || (choice.sphere > 0 && int(found.size()) < choice.sphere)) continue;
    const Circle& s = found[choice.sphere > 0 ? choice.sphere - 1 : 0].circle;
    covariance += found[choice.sphere > 0 ? choice.sphere - 1 : 0].circle_covariance;
    cx.push_back(s.cx_px);
    cy.push_back(s.cy_px);
    r.push_back(s.radius_px);
  }
  if (r.empty()) {
    if (choice.sphere > 0 && most > 0) {
      throw UsageError("--sphere " + std::to_string(choice.sphere) + ": only " +
                       std::to_string(most) + " spheres found");
    }
    throw FitFailure(labels.front() +
                     ": no sphere found; give the circle with --circle CX,CY,R or a --mask");
  }
  const Circle circle{Median(cx), Median(cy), Median(r)};
  DetectedSphere chosen;
  chosen.circle = circle;
  chosen.circle_covariance = covariance / double(r.size());
  std::string line = "sphere detected in " + std::to_string(r.size()) + " of " +
                     std::to_string(images.size()) + " images: " + CircleText(circle);
  if (most > 1 && choice.sphere == 0) {
    line += "; " + std::to_string(most) +
            " spheres in view, using the best (choose with --sphere K, see ctfit detect)";
  }
  Log(command, line);
  return chosen;
}

std::vector<DetectedSphere> ChooseSpheres(const SphereChoice& choice,
                                          const std::vector<std::string>& labels,
                                          const std::vector<std::shared_ptr<Image>>& images,
                                          const std::string& command,
                                          bool detect_each) {
  if (!detect_each || !choice.circle.empty() || !choice.mask.empty()) {
    return std::vector<DetectedSphere>(images.size(),
                                       ChooseSphere(choice, labels, images, command));
  }
  std::vector<DetectedSphere> circles;
  for (size_t k = 0; k < images.size(); ++k) {
    const auto found = DetectSpheres(*images[k]);
    const size_t want = choice.sphere > 0 ? size_t(choice.sphere) : 1;
    if (found.size() < want) {
      if (!found.empty()) {
        throw UsageError(labels[k] + ": --sphere " + std::to_string(choice.sphere) + ": only " +
                         std::to_string(found.size()) + " spheres found");
      }
      throw FitFailure(labels[k] +
                       ": no sphere found; give the circle with --circle CX,CY,R or a --mask");
    }
    circles.push_back(found[want - 1]);
  }
  Log(command,
      "sphere detected in each of " + std::to_string(images.size()) + " images; first " +
          CircleText(circles.front().circle));
  return circles;
}

}  // namespace ctfit::cli
