// The circle a command works on: given, from a mask's boundary, or detected
// (one circle for all images, or each image's own).
#include "ctfit/app/sphere_choice.h"

#include <algorithm>
#include <cstdio>

#include "ctfit/app/errors.h"
#include "ctfit/detect/sphere_detector.h"
#include "ctfit/image/image_io.h"
#include "ctfit/util/median.h"
#include "ctfit/util/parse.h"

namespace ctfit {

namespace {

// The hint when detection found nothing at the threshold: the best circle
// below it, if there is one, and what to do.
[[noreturn]] void ThrowNoSphere(const std::string& label,
                                const Image& image,
                                double min_confidence) {
  DetectOptions any;
  any.min_confidence = 0.0;
  const auto weak = min_confidence > 0 ? DetectSpheres(image, any) : std::vector<DetectedSphere>{};
  std::string why = label + ": no sphere found";
  if (!weak.empty()) {
    char text[160];
    std::snprintf(
        text,
        sizeof(text),
        " (the best circle, %s, has confidence %.2f < --min-confidence %.2f%s)",
        CircleText(weak.front().circle).c_str(),
        weak.front().confidence,
        min_confidence,
        weak.front().confidence < kDefaultMinConfidence ? ": its shading looks flat" : "");
    why += text;
  }
  throw FitFailure(why + "; give the circle with --circle CX,CY,R or a --mask");
}

// Image k's detections without those overlapping the excluded circle.
std::vector<DetectedSphere> Detect(const Image& image,
                                   const DetectOptions& options,
                                   const SphereChoice& choice,
                                   size_t k) {
  std::vector<DetectedSphere> found = DetectSpheres(image, options);
  if (choice.exclude.empty()) return found;
  const Circle& away = choice.exclude[choice.exclude.size() == 1 ? 0 : k];
  found.erase(
      std::remove_if(found.begin(),
                     found.end(),
                     [&](const DetectedSphere& s) { return CirclesOverlap(s.circle, away); }),
      found.end());
  return found;
}

std::string Spheres(size_t count) {
  return std::to_string(count) + (count == 1 ? " sphere" : " spheres");
}

std::string ConfidenceText(double confidence) {
  char text[48];
  std::snprintf(text, sizeof(text), ", confidence %.2f", confidence);
  return text;
}

}  // namespace

std::string CircleText(const Circle& c) {
  char text[96];
  std::snprintf(text, sizeof(text), "(%.2f, %.2f) r %.2f px", c.cx_px, c.cy_px, c.radius_px);
  return text;
}

DetectedSphere ChooseSphere(const SphereChoice& choice,
                            const std::vector<std::string>& labels,
                            const std::vector<std::shared_ptr<Image>>& images,
                            const ChoiceLog& log) {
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
    DetectedSphere s =
        SphereFromMask(choice.mask_image ? *choice.mask_image : ReadMaskImage(choice.mask));
    // Reported, not enforced: the user drew the mask.
    if (!images.empty()) s.confidence = SphereShadingEvidence(*images[0], s.circle).confidence;
    if (log)
      log("sphere from mask " + choice.mask + ": " + CircleText(s.circle) +
          ConfidenceText(s.confidence));
    return s;
  }
  DetectOptions options;
  options.min_confidence = choice.min_confidence;
  std::vector<double> cx, cy, r, confidence;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  size_t most = 0;
  for (size_t k = 0; k < images.size(); ++k) {
    const auto found = Detect(*images[k], options, choice, k);
    most = std::max(most, found.size());
    if (found.empty() || (choice.sphere > 0 && int(found.size()) < choice.sphere)) continue;
    const Circle& s = found[choice.sphere > 0 ? choice.sphere - 1 : 0].circle;
    covariance += found[choice.sphere > 0 ? choice.sphere - 1 : 0].circle_covariance;
    confidence.push_back(found[choice.sphere > 0 ? choice.sphere - 1 : 0].confidence);
    cx.push_back(s.cx_px);
    cy.push_back(s.cy_px);
    r.push_back(s.radius_px);
  }
  if (r.empty()) {
    if (choice.sphere > 0 && most > 0) {
      throw UsageError("--sphere " + std::to_string(choice.sphere) + ": only " + Spheres(most) +
                       " found");
    }
    ThrowNoSphere(labels.front(), *images.front(), choice.min_confidence);
  }
  const Circle circle{Median(cx), Median(cy), Median(r)};
  DetectedSphere chosen;
  chosen.circle = circle;
  chosen.circle_covariance = covariance / double(r.size());
  chosen.confidence = Median(confidence);
  std::string line = "sphere detected in " + std::to_string(r.size()) + " of " +
                     std::to_string(images.size()) + " images: " + CircleText(circle) +
                     ConfidenceText(chosen.confidence);
  if (most > 1 && choice.sphere == 0) {
    line += "; " + std::to_string(most) +
            " spheres in view, using the best (choose with --sphere K, see ctfit detect)";
  }
  if (log) log(line);
  return chosen;
}

std::vector<DetectedSphere> ChooseSpheres(const SphereChoice& choice,
                                          const std::vector<std::string>& labels,
                                          const std::vector<std::shared_ptr<Image>>& images,
                                          const ChoiceLog& log,
                                          bool detect_each) {
  if (!detect_each || !choice.circle.empty() || !choice.mask.empty()) {
    return std::vector<DetectedSphere>(images.size(), ChooseSphere(choice, labels, images, log));
  }
  DetectOptions options;
  options.min_confidence = choice.min_confidence;
  std::vector<DetectedSphere> circles;
  for (size_t k = 0; k < images.size(); ++k) {
    const auto found = Detect(*images[k], options, choice, k);
    const size_t want = choice.sphere > 0 ? size_t(choice.sphere) : 1;
    if (found.size() < want) {
      if (!found.empty()) {
        throw UsageError(labels[k] + ": --sphere " + std::to_string(choice.sphere) + ": only " +
                         Spheres(found.size()) + " found");
      }
      ThrowNoSphere(labels[k], *images[k], choice.min_confidence);
    }
    circles.push_back(found[want - 1]);
  }
  if (log)
    log("sphere detected in each of " + std::to_string(images.size()) + " images; first " +
        CircleText(circles.front().circle) + ConfidenceText(circles.front().confidence));
  return circles;
}

}  // namespace ctfit
