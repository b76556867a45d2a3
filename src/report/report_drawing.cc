// Measured labels, the pixels-used legend and the light plot of the fit
// report (report_drawing.h).
#include "report_drawing.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

namespace ctfit::report_internal {
namespace {

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;

// The uses the legend names, in its order (kBackground is the panel's ground).
constexpr PixelUse kLegendOrder[] = {PixelUse::kUsed,
                                     PixelUse::kCensored,
                                     PixelUse::kSaturated,
                                     PixelUse::kMasked,
                                     PixelUse::kNonFinite,
                                     PixelUse::kRim,
                                     PixelUse::kUnsampled};

int LineHeight(double scale) {
  int baseline = 0;
  const cv::Size s = cv::getTextSize("Hg", kFont, scale, 1, &baseline);
  return s.height + baseline + 4;
}

// The legend's layout: each entry's top-left, and the height. A swatch is
// a square of the text's height before its name.
int LayOutLegend(int width, double scale, std::vector<cv::Point>* at) {
  const int line = LineHeight(scale);
  const int swatch = line - 6;
  int x = 0, y = 0;
  for (PixelUse u : kLegendOrder) {
    const int w = swatch + 4 + TextWidth(PixelUseName(u), scale) + 12;
    if (x > 0 && x + w > width) {
      x = 0;
      y += line;
    }
    if (at) at->push_back({x, y});
    x += w;
  }
  return y + line;
}

// Where direction `l` (unit, camera frame) falls in the plot.
cv::Point PlotPoint(const cv::Rect& box, const Eigen::Vector3d& l) {
  const double radius = 0.5 * (box.width - 24);
  const double theta = std::acos(std::clamp(l.z(), -1.0, 1.0));  // from the view axis
  const double rho = radius * std::min(theta, M_PI / 2) / (M_PI / 2);
  const double phi = std::atan2(l.y(), l.x());
  const cv::Point centre(box.x + box.width / 2, box.y + box.height / 2);
  return {centre.x + int(std::lround(rho * std::cos(phi))),
          centre.y - int(std::lround(rho * std::sin(phi)))};  // y up in the camera frame
}

}  // namespace

int TextWidth(const std::string& text, double scale) {
  int baseline = 0;
  return cv::getTextSize(text, kFont, scale, 1, &baseline).width;
}

void Label(cv::Mat& m,
           const std::string& text,
           cv::Point at,
           double scale,
           int max_width,
           const cv::Scalar& color) {
  std::string shown = text;
  if (TextWidth(shown, scale) > max_width) {
    while (!shown.empty() && TextWidth(shown + "...", scale) > max_width) shown.pop_back();
    shown += "...";
  }
  cv::putText(m, shown, at, kFont, scale, color, 1, cv::LINE_AA);
}

std::vector<std::string> WrapToWidth(const std::vector<std::string>& words,
                                     const std::string& separator,
                                     double scale,
                                     int width) {
  std::vector<std::string> lines(1);
  // Appends `piece` to the last line after `join`, or starts a line with
  // `indent` + piece where it would not fit.
  auto place = [&](const std::string& piece, const std::string& join, const std::string& indent) {
    if (lines.back().empty()) {
      lines.back() = piece;
    } else if (TextWidth(lines.back() + join + piece, scale) <= width) {
      lines.back() += join + piece;
    } else {
      lines.push_back(indent + piece);
    }
  };
  for (const std::string& word : words) {
    if (TextWidth(word, scale) <= width) {
      place(word, separator, "");
      continue;
    }
    // Too long for a line of its own: broken at its spaces, the lines after
    // the first indented. A single token wider than a line is cut when drawn.
    bool first = true;
    for (size_t at = 0; at <= word.size();) {
      size_t end = word.find(' ', at);
      if (end == std::string::npos) end = word.size();
      place(word.substr(at, end - at), first ? separator : " ", "  ");
      first = false;
      at = end + 1;
    }
  }
  if (lines.back().empty()) lines.pop_back();
  return lines;
}

cv::Vec3b PixelUseColor(PixelUse use) {
  switch (use) {  // BGR
    case PixelUse::kUsed:
      return {60, 170, 60};  // green
    case PixelUse::kCensored:
      return {0, 200, 255};  // orange-yellow
    case PixelUse::kSaturated:
      return {40, 40, 230};  // red
    case PixelUse::kMasked:
      return {200, 110, 40};  // blue
    case PixelUse::kNonFinite:
      return {200, 60, 200};  // magenta
    case PixelUse::kRim:
      return {110, 110, 110};  // grey
    case PixelUse::kUnsampled:
      return {160, 200, 230};  // pale
    case PixelUse::kBackground:
      break;
  }
  return {50, 50, 50};
}

int DrawPixelUseLegend(cv::Mat& m, cv::Point origin, int width, double scale) {
  std::vector<cv::Point> at;
  const int height = LayOutLegend(width, scale, &at);
  const int swatch = LineHeight(scale) - 6;
  for (size_t k = 0; k < at.size(); ++k) {
    const cv::Point p = origin + at[k];
    cv::rectangle(m,
                  {p.x, p.y + 1},
                  {p.x + swatch - 1, p.y + swatch},
                  cv::Scalar(PixelUseColor(kLegendOrder[k])),
                  cv::FILLED);
    Label(m, PixelUseName(kLegendOrder[k]), {p.x + swatch + 4, p.y + swatch}, scale, width);
  }
  return height;
}

int PixelUseLegendHeight(int width, double scale) { return LayOutLegend(width, scale, nullptr); }

void DrawLightPlot(cv::Mat& m,
                   const cv::Rect& box,
                   const std::vector<Eigen::Vector3d>& others,
                   const std::optional<Eigen::Vector3d>& fitted,
                   const std::optional<Eigen::Vector3d>& given) {
  const cv::Point centre(box.x + box.width / 2, box.y + box.height / 2);
  const double radius = 0.5 * (box.width - 24);
  const cv::Scalar ring(80, 80, 80);
  for (int deg : {30, 60, 90}) {
    cv::circle(m, centre, int(std::lround(radius * deg / 90.0)), ring, 1, cv::LINE_AA);
  }
  cv::line(m, {centre.x - int(radius), centre.y}, {centre.x + int(radius), centre.y}, ring);
  cv::line(m, {centre.x, centre.y - int(radius)}, {centre.x, centre.y + int(radius)}, ring);
  Label(m, "90", {centre.x + int(radius) - 16, centre.y - 3}, 0.35, 30, ring);
  for (const Eigen::Vector3d& l : others)
    cv::circle(m, PlotPoint(box, l), 2, cv::Scalar(120, 120, 120), cv::FILLED, cv::LINE_AA);
  const cv::Scalar given_color(255, 200, 80), fitted_color(0, 160, 255);
  if (given) cv::circle(m, PlotPoint(box, *given), 6, given_color, 2, cv::LINE_AA);
  if (fitted) cv::circle(m, PlotPoint(box, *fitted), 4, fitted_color, cv::FILLED, cv::LINE_AA);
  const int bottom = box.y + box.height - 5;
  if (fitted && given) {
    char text[64];
    std::snprintf(text,
                  sizeof(text),
                  "fitted (dot) %.2f deg from given (ring)",
                  std::acos(std::clamp(fitted->normalized().dot(given->normalized()), -1.0, 1.0)) *
                      180 / M_PI);
    Label(m, text, {box.x + 3, bottom}, 0.36, box.width - 6);
  } else if (fitted) {
    Label(m, "fitted (dot); none given", {box.x + 3, bottom}, 0.36, box.width - 6);
  } else if (given) {
    Label(m, "given (ring); not fitted", {box.x + 3, bottom}, 0.36, box.width - 6);
  }
}

}  // namespace ctfit::report_internal
