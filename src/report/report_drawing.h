#pragma once
// Drawing pieces of the fit report (fit_report.h): text that is measured
// before it is placed, so that no label runs into another, the pixels-used
// colours with their legend, and the polar plot of light directions. OpenCV
// stays inside src/report/.

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "ctfit/fit/pixel_use.h"

namespace ctfit::report_internal {

const cv::Scalar kText(230, 230, 230);
const cv::Scalar kBackground(32, 32, 32);

// The width in px of `text` at `scale` (Hershey simplex, thickness 1).
int TextWidth(const std::string& text, double scale);
// Draws `text` with its baseline at `at`, cut (with "...") to `max_width` px.
void Label(cv::Mat& m,
           const std::string& text,
           cv::Point at,
           double scale,
           int max_width,
           const cv::Scalar& color = kText);
// `words` joined by `separator` into lines no wider than `width` px at
// `scale`; a word wider than a line on its own is broken at `width`.
std::vector<std::string> WrapToWidth(const std::vector<std::string>& words,
                                     const std::string& separator,
                                     double scale,
                                     int width);

// The colour (BGR) the pixels-used panel gives each PixelUse.
cv::Vec3b PixelUseColor(PixelUse use);
// The legend of the pixels-used panel's colours, as swatches and names laid
// left to right within `width` px from `origin` (the first line's top-left),
// wrapping as needed; returns the height used, px.
int DrawPixelUseLegend(cv::Mat& m, cv::Point origin, int width, double scale);
// The legend's height without drawing it.
int PixelUseLegendHeight(int width, double scale);

// A polar plot of light directions in the camera frame (x right, y up, z
// toward the camera) in the square at `box`: angle from the view axis as the
// radius (rings at 30, 60, 90 degrees), azimuth as the angle. `others` are
// drawn faint; `fitted` as a filled dot and `given` as a ring, with the angle
// between them when both exist.
void DrawLightPlot(cv::Mat& m,
                   const cv::Rect& box,
                   const std::vector<Eigen::Vector3d>& others,
                   const std::optional<Eigen::Vector3d>& fitted,
                   const std::optional<Eigen::Vector3d>& given);

}  // namespace ctfit::report_internal
