#include "ctfit/report/fit_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "ctfit/fit/fit_summary.h"
#include "ctfit/image/color.h"
#include "ctfit/image/image_io.h"

namespace ctfit {
namespace {

constexpr int kPanel = 240;  // panel side, px
constexpr int kGap = 8;
constexpr int kHeaderLine = 20;  // px per header line
constexpr int kRowExtra = 44;    // title above, color scale and labels below a panel row

const cv::Scalar kText(230, 230, 230);
const cv::Scalar kBackground(32, 32, 32);

double Luma(const float* p) { return Rec709Luminance(p); }

// OpenCV's Hershey fonts draw ASCII only.
std::string Ascii(std::string text) {
  const std::pair<std::string, std::string> swaps[] = {{"\u00b1", "+-"}, {"\u00b7", "*"}};
  for (const auto& [from, to] : swaps) {
    for (size_t at = text.find(from); at != std::string::npos; at = text.find(from, at))
      text.replace(at, from.size(), to);
  }
  return text;
}

// The header: the fit's summary with every parameter's verdict (as the CLI
// prints it), wrapped to the report's width, then its warnings.
std::vector<std::string> HeaderLines(const FitResult& result, bool first_images_only) {
  constexpr size_t kChars = 130;
  std::vector<std::string> parts = ParameterSummaries(result);
  char tail[160];
  std::snprintf(tail,
                sizeof(tail),
                "rmse %.3g, %zu px, %d iterations (%s)%s",
                result.rmse,
                result.pixels,
                result.iterations,
                result.converged ? "converged" : result.termination.c_str(),
                first_images_only ? ", first images only" : "");
  parts.push_back(tail);
  std::vector<std::string> lines = {"ctfit fit:"};
  for (const std::string& part : parts) {
    const std::string p = Ascii(part);
    if (lines.back().size() + p.size() + 2 > kChars && lines.back() != "ctfit fit:")
      lines.push_back("  ");
    lines.back() += (lines.back().size() > 2 && lines.back().back() != ':' ? ", " : " ") + p;
  }
  for (const std::string& w : result.warnings) {
    std::string text = "warning: " + Ascii(w);
    if (text.size() > kChars + 20) text = text.substr(0, kChars + 17) + "...";
    lines.push_back(text);
  }
  return lines;
}
double Luma(const Eigen::Vector3d& p) { return Rec709Luminance(p[0], p[1], p[2]); }

cv::Vec3b Srgb(const Eigen::Vector3d& linear, double white) {
  cv::Vec3b out;
  for (int c = 0; c < 3; ++c)
    out[2 - c] = cv::saturate_cast<uchar>(255.0 * LinearToSrgb(linear[c] / white));  // BGR
  return out;
}

// Diverging blue - white - red for t in [-1, 1].
cv::Vec3b Diverging(double t) {
  t = std::clamp(t, -1.0, 1.0);
  const double a = std::abs(t);
  const uchar fade = cv::saturate_cast<uchar>(255 * (1 - a));
  return t < 0 ? cv::Vec3b(255, fade, fade) : cv::Vec3b(fade, fade, 255);  // BGR
}

void Label(cv::Mat& m, const std::string& text, cv::Point at, double scale = 0.45) {
  cv::putText(m, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, kText, 1, cv::LINE_AA);
}

}  // namespace

void WriteFitReport(const std::string& path,
                    const std::vector<Observation>& observations,
                    const FitResult& result,
                    const PixelSelection& selection,
                    int max_rows) {
  const int rows = std::min<int>(max_rows, int(observations.size()));
  const int panels = 5;
  const int width = panels * kPanel + (panels + 1) * kGap;
  const std::vector<std::string> header = HeaderLines(result, rows < int(observations.size()));
  const int header_height = 8 + kHeaderLine * int(header.size());
  const int height = header_height + rows * (kPanel + kRowExtra) + kGap;
  cv::Mat canvas(height, width, CV_8UC3, kBackground);
  char line[256];
  const Material& m = result.material;
  for (size_t k = 0; k < header.size(); ++k)
    Label(canvas, header[k], {kGap, 19 + kHeaderLine * int(k)}, 0.5);
  const char* titles[] = {
      "input", "fitted", "residual (input - fit)", "pixels used", "row through highlight"};

  for (int k = 0; k < rows; ++k) {
    const Observation& o = observations[k];
    const Image& img = *o.image;
    const Circle& c = o.sphere;
    const Eigen::Vector3d l = o.light.normalized();
    // The crop: the sphere and a 6% margin, mapped onto a square panel.
    const double half = 1.06 * c.radius_px;
    const double px_per_panel = 2 * half / kPanel;
    const int top = header_height + k * (kPanel + kRowExtra) + 16;
    for (int p = 0; p < panels; ++p)
      Label(canvas, titles[p], {kGap + p * (kPanel + kGap), top - 3}, 0.42);

    // Exposure: the input's 99.5th percentile inside the disc.
    std::vector<double> lum;
    for (int r = std::max(0, int(c.cy_px - c.radius_px));
         r < std::min(img.height, int(c.cy_px + c.radius_px) + 1);
         ++r)
      for (int col = std::max(0, int(c.cx_px - c.radius_px));
           col < std::min(img.width, int(c.cx_px + c.radius_px) + 1);
           ++col)
        if (NormalizedRadius(c, col + 0.5, r + 0.5) < 1)
          lum.push_back(Luma(img.At(col, r)) / Luma(o.intensity));
    if (lum.empty()) continue;
    std::nth_element(lum.begin(), lum.begin() + size_t(0.995 * (lum.size() - 1)), lum.end());
    const double white = std::max(1e-6, lum[size_t(0.995 * (lum.size() - 1))]);
    const double scale = 3.0 * std::max(result.rmse, 1e-9);  // residual color scale: +-3 rmse

    double best = -1;
    int highlight_row = kPanel / 2;
    for (int v = 0; v < kPanel; ++v) {
      for (int u = 0; u < kPanel; ++u) {
        const double x = c.cx_px - half + (u + 0.5) * px_per_panel;
        const double y = c.cy_px - half + (v + 0.5) * px_per_panel;
        const int col = int(std::floor(x)), row = int(std::floor(y));
        const bool in_image = col >= 0 && row >= 0 && col < img.width && row < img.height;
        Eigen::Vector3d measured = Eigen::Vector3d::Zero();
        if (in_image) {
          const float* p = img.At(col, row);
          measured = Eigen::Vector3d(p[0], p[1], p[2]).cwiseQuotient(o.intensity);
        }
        canvas.at<cv::Vec3b>(top + v, kGap + u) =
            in_image ? Srgb(measured, white) : cv::Vec3b(0, 0, 0);
        const auto n = SphereNormalAt(c, col + 0.5, row + 0.5);
        if (!n || !in_image) continue;
        const Eigen::Vector3d fitted = ShadeMaterial(m, *n, l, Eigen::Vector3d::Ones());
        canvas.at<cv::Vec3b>(top + v, 2 * kGap + kPanel + u) = Srgb(fitted, white);
        if (Luma(fitted) > best) {
          best = Luma(fitted);
          highlight_row = v;
        }
        const bool used = NormalizedRadius(c, col + 0.5, row + 0.5) < selection.rim_fraction &&
                          PixelInsideCircle(c, col, row);
        const bool saturated = img.IsSaturated(col, row);
        const double residual = Luma(measured) - Luma(fitted);
        // A saturated pixel the fit predicts brighter than its clipped value
        // agrees with it (a censored residual of 0): neutral, not blue.
        const bool agrees = saturated && residual < 0;
        canvas.at<cv::Vec3b>(top + v, 3 * kGap + 2 * kPanel + u) =
            !used ? cv::Vec3b(70, 70, 70)
                  : (agrees ? cv::Vec3b(255, 255, 255) : Diverging(residual / scale));
        canvas.at<cv::Vec3b>(top + v, 4 * kGap + 3 * kPanel + u) =
            !used ? cv::Vec3b(50, 50, 50)
                  : (saturated ? cv::Vec3b(40, 40, 230) : cv::Vec3b(60, 170, 60));
      }
    }
    // Color scale under the residual panel.
    const int bar_y = top + kPanel + 3;
    for (int u = 0; u < kPanel; ++u) {
      const cv::Vec3b color = Diverging(2.0 * (u + 0.5) / kPanel - 1.0);
      cv::line(canvas,
               {3 * kGap + 2 * kPanel + u, bar_y},
               {3 * kGap + 2 * kPanel + u, bar_y + 5},
               cv::Scalar(color));
    }
    std::snprintf(line, sizeof(line), "-%.2g", scale);
    Label(canvas, line, {3 * kGap + 2 * kPanel, bar_y + 16}, 0.38);
    std::snprintf(line, sizeof(line), "+%.2g", scale);
    Label(canvas, line, {3 * kGap + 3 * kPanel - 40, bar_y + 16}, 0.38);
    Label(canvas, "green used, red saturated", {4 * kGap + 3 * kPanel, bar_y + 14}, 0.38);

    // The profile along the highlight's row: measured dots, fitted line.
    const int plot_x = 5 * kGap + 4 * kPanel;
    cv::rectangle(
        canvas, {plot_x, top}, {plot_x + kPanel - 1, top + kPanel - 1}, cv::Scalar(60, 60, 60));
    cv::line(canvas,
             {kGap, top + highlight_row},
             {kGap + kPanel - 1, top + highlight_row},
             cv::Scalar(0, 200, 255));
    const double y_max = 1.1 * std::max(white, best);
    std::vector<cv::Point> fitted_line;
    for (int u = 0; u < kPanel; ++u) {
      const double x = c.cx_px - half + (u + 0.5) * px_per_panel;
      const double y = c.cy_px - half + (highlight_row + 0.5) * px_per_panel;
      const int col = int(std::floor(x)), row = int(std::floor(y));
      if (col < 0 || row < 0 || col >= img.width || row >= img.height) continue;
      const auto n = SphereNormalAt(c, col + 0.5, row + 0.5);
      if (!n) continue;
      auto to_y = [&](double value) {
        return top + kPanel - 1 - int(std::clamp(value / y_max, 0.0, 1.0) * (kPanel - 1));
      };
      const float* p = img.At(col, row);
      const double measured = Luma(Eigen::Vector3d(p[0], p[1], p[2]).cwiseQuotient(o.intensity));
      cv::circle(canvas, {plot_x + u, to_y(measured)}, 1, cv::Scalar(230, 230, 230), cv::FILLED);
      fitted_line.push_back(
          {plot_x + u, to_y(Luma(ShadeMaterial(m, *n, l, Eigen::Vector3d::Ones())))});
    }
    if (fitted_line.size() > 1)
      cv::polylines(canvas, fitted_line, false, cv::Scalar(0, 160, 255), 1, cv::LINE_AA);
    Label(canvas, "dots measured, line fitted", {plot_x + 4, top + 14}, 0.38);
    std::string name = o.label.substr(o.label.find_last_of('/') + 1);
    Label(canvas, name, {kGap + 3, top + kPanel - 6}, 0.4);
  }
  // OpenCV draws BGR; the writer takes RGB.
  cv::Mat rgb;
  cv::cvtColor(canvas, rgb, cv::COLOR_BGR2RGB);
  std::vector<uint8_t> bytes(rgb.data, rgb.data + rgb.total() * 3);
  WriteDisplayImage(path, width, height, bytes);
}

}  // namespace ctfit
