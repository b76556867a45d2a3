// The detection overlay picture (overlay.h).
#include "ctfit/detect/overlay.h"

#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <utility>

#include "ctfit/image/image_io.h"
#include "ctfit/image/tone_map.h"

namespace ctfit {

void WriteDetectionOverlay(const std::string& path,
                           const Image& image,
                           const std::vector<DetectedSphere>& spheres) {
  std::vector<uint8_t> rgb = ToneMapToSrgb8(image, AutoExposureWhite(image));
  cv::Mat picture(image.height, image.width, CV_8UC3, rgb.data());
  // Sub-pixel drawing: OpenCV takes fixed-point coordinates with `shift`
  // fractional bits; its pixel (c, r) centre is at integer (c, r), ours at +0.5.
  constexpr int kShift = 4;
  const double unit = 1 << kShift;
  const int thickness = std::max(1, std::min(image.width, image.height) / 400);
  const double font = std::max(0.4, std::min(image.width, image.height) / 600.0);
  // Every mark is drawn twice: a black stroke two pixels wider, then the
  // colour on it, so it shows on bright and dark backgrounds alike.
  const cv::Scalar outline(0, 0, 0);
  for (size_t k = 0; k < spheres.size(); ++k) {
    const Circle& c = spheres[k].circle;
    const cv::Scalar color = k == 0 ? cv::Scalar(40, 255, 40) : cv::Scalar(255, 200, 0);
    const cv::Point centre(int(std::lround((c.cx_px - 0.5) * unit)),
                           int(std::lround((c.cy_px - 0.5) * unit)));
    const int arm = int(std::max(4.0, 0.05 * c.radius_px) * unit);
    char label[48];
    std::snprintf(label, sizeof(label), "%zu: %.2f", k + 1, spheres[k].confidence);
    const cv::Point text_at(int(c.cx_px + 0.72 * c.radius_px), int(c.cy_px - 0.72 * c.radius_px));
    for (const auto& [stroke, width] : {std::pair{outline, thickness + 2}, {color, thickness}}) {
      const int radius = int(std::lround(c.radius_px * unit));
      cv::circle(picture, centre, radius, stroke, width, cv::LINE_AA, kShift);
      cv::line(picture,
               centre - cv::Point(arm, 0),
               centre + cv::Point(arm, 0),
               stroke,
               width,
               cv::LINE_AA,
               kShift);
      cv::line(picture,
               centre - cv::Point(0, arm),
               centre + cv::Point(0, arm),
               stroke,
               width,
               cv::LINE_AA,
               kShift);
      cv::putText(
          picture, label, text_at, cv::FONT_HERSHEY_SIMPLEX, font, stroke, width, cv::LINE_AA);
    }
  }
  WriteDisplayImage(path, image.width, image.height, rgb);
}

}  // namespace ctfit
