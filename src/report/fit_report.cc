// The fit report picture (fit_report.h): a header of the fit's summary, then
// one row of panels per image, drawn with OpenCV.
#include "ctfit/report/fit_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "ctfit/fit/fit_summary.h"
#include "ctfit/image/color.h"
#include "ctfit/image/image_io.h"

namespace ctfit {
namespace {

constexpr int kPanels = 5;   // input, fitted, residual, pixels used, profile
constexpr int kPanel = 240;  // panel side, px
constexpr int kGap = 8;
constexpr int kHeaderLine = 20;  // px per header line
constexpr int kRowExtra = 44;    // title above, color scale and labels below a panel row

const cv::Scalar kText(230, 230, 230);
const cv::Scalar kBackground(32, 32, 32);

double Luma(const float* p) { return Rec709Luminance(p); }
double Luma(const Eigen::Vector3d& p) { return Rec709Luminance(p[0], p[1], p[2]); }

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
std::vector<std::string> HeaderLines(const FitResult& result, const std::string& note) {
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
                note.c_str());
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

// Left edge of panel p (0 = input ... kPanels - 1 = profile), canvas px.
int PanelLeft(int p) { return kGap + p * (kPanel + kGap); }

// One observation's row: the crop (the sphere and a 6% margin, mapped onto
// a square panel), its place on the canvas, and the exposure.
struct ReportRow {
  const Observation& o;
  const Image& img;
  const Circle& c;
  Eigen::Vector3d l;    // unit, toward the light
  double half;          // half the crop's side, image px
  double px_per_panel;  // image px per panel px
  int top;              // canvas row of the panels' top edge
  double white = 1.0;   // linear value shown as white

  ReportRow(const Observation& observation, int top_px)
      : o(observation),
        img(*observation.image),
        c(observation.sphere),
        l(observation.light.normalized()),
        half(1.06 * c.radius_px),
        px_per_panel(2 * half / kPanel),
        top(top_px) {}

  // The image pixel (col, row) under panel pixel (u, v).
  cv::Point ImagePixel(int u, int v) const {
    const double x = c.cx_px - half + (u + 0.5) * px_per_panel;
    const double y = c.cy_px - half + (v + 0.5) * px_per_panel;
    return {int(std::floor(x)), int(std::floor(y))};
  }
  bool InImage(const cv::Point& p) const {
    return p.x >= 0 && p.y >= 0 && p.x < img.width && p.y < img.height;
  }
  // The pixel's value per unit light intensity.
  Eigen::Vector3d Measured(const cv::Point& p) const {
    const float* v = img.At(p.x, p.y);
    return Eigen::Vector3d(v[0], v[1], v[2]).cwiseQuotient(o.intensity);
  }
};

// Exposure: the 99.5th percentile of the input's luminance (per unit light)
// inside the disc; nothing if the disc holds no pixel.
std::optional<double> Exposure(const ReportRow& row) {
  const Image& img = row.img;
  const Circle& c = row.c;
  std::vector<double> lum;
  for (int r = std::max(0, int(c.cy_px - c.radius_px));
       r < std::min(img.height, int(c.cy_px + c.radius_px) + 1);
       ++r)
    for (int col = std::max(0, int(c.cx_px - c.radius_px));
         col < std::min(img.width, int(c.cx_px + c.radius_px) + 1);
         ++col)
      if (NormalizedRadius(c, col + 0.5, r + 0.5) < 1)
        lum.push_back(Luma(img.At(col, r)) / Luma(row.o.intensity));
  if (lum.empty()) return std::nullopt;
  std::nth_element(lum.begin(), lum.begin() + size_t(0.995 * (lum.size() - 1)), lum.end());
  return std::max(1e-6, lum[size_t(0.995 * (lum.size() - 1))]);
}

// The image panels: input, fitted, residual (on +-`scale`) and pixels used.
// Returns the panel row where the fitted luminance peaks, and that peak.
std::pair<int, double> DrawImagePanels(cv::Mat& canvas,
                                       const ReportRow& row,
                                       const Material& m,
                                       const PixelSelection& selection,
                                       double scale) {
  double best = -1;
  int highlight_row = kPanel / 2;
  for (int v = 0; v < kPanel; ++v) {
    for (int u = 0; u < kPanel; ++u) {
      const cv::Point p = row.ImagePixel(u, v);
      const bool in_image = row.InImage(p);
      const Eigen::Vector3d measured = in_image ? row.Measured(p) : Eigen::Vector3d::Zero();
      canvas.at<cv::Vec3b>(row.top + v, PanelLeft(0) + u) =
          in_image ? Srgb(measured, row.white) : cv::Vec3b(0, 0, 0);
      const auto n = SphereNormalAt(row.c, p.x + 0.5, p.y + 0.5);
      if (!n || !in_image) continue;
      const Eigen::Vector3d fitted = ShadeMaterial(m, *n, row.l, Eigen::Vector3d::Ones());
      canvas.at<cv::Vec3b>(row.top + v, PanelLeft(1) + u) = Srgb(fitted, row.white);
      if (Luma(fitted) > best) {
        best = Luma(fitted);
        highlight_row = v;
      }
      const bool used = NormalizedRadius(row.c, p.x + 0.5, p.y + 0.5) < selection.rim_fraction &&
                        PixelInsideCircle(row.c, p.x, p.y);
      const bool saturated = row.img.IsSaturated(p.x, p.y);
      const double residual = Luma(measured) - Luma(fitted);
      // A saturated pixel the fit predicts brighter than its clipped value
      // agrees with it (a censored residual of 0): neutral, not blue.
      const bool agrees = saturated && residual < 0;
      canvas.at<cv::Vec3b>(row.top + v, PanelLeft(2) + u) =
          !used ? cv::Vec3b(70, 70, 70)
                : (agrees ? cv::Vec3b(255, 255, 255) : Diverging(residual / scale));
      canvas.at<cv::Vec3b>(row.top + v, PanelLeft(3) + u) =
          !used ? cv::Vec3b(50, 50, 50)
                : (saturated ? cv::Vec3b(40, 40, 230) : cv::Vec3b(60, 170, 60));
    }
  }
  return {highlight_row, best};
}

// The residual's color scale under its panel, and the used-pixels legend.
void DrawColorScale(cv::Mat& canvas, int top, double scale) {
  const int bar_y = top + kPanel + 3;
  for (int u = 0; u < kPanel; ++u) {
    const cv::Vec3b color = Diverging(2.0 * (u + 0.5) / kPanel - 1.0);
    cv::line(canvas, {PanelLeft(2) + u, bar_y}, {PanelLeft(2) + u, bar_y + 5}, cv::Scalar(color));
  }
  char line[32];
  std::snprintf(line, sizeof(line), "-%.2g", scale);
  Label(canvas, line, {PanelLeft(2), bar_y + 16}, 0.38);
  std::snprintf(line, sizeof(line), "+%.2g", scale);
  // Right-aligned to the bar's end: a fixed offset ran into the next panel's
  // legend for wide numbers ("+0.0033green used").
  int baseline = 0;
  const cv::Size size = cv::getTextSize(line, cv::FONT_HERSHEY_SIMPLEX, 0.38, 1, &baseline);
  Label(canvas, line, {PanelLeft(2) + kPanel - size.width, bar_y + 16}, 0.38);
  Label(canvas, "green used, red saturated", {PanelLeft(3), bar_y + 14}, 0.38);
}

// The profile along the highlight's row: measured dots, fitted line, and the
// row marked on the input panel.
void DrawProfile(
    cv::Mat& canvas, const ReportRow& row, const Material& m, int highlight_row, double best) {
  const int top = row.top;
  const int plot_x = PanelLeft(4);
  cv::rectangle(
      canvas, {plot_x, top}, {plot_x + kPanel - 1, top + kPanel - 1}, cv::Scalar(60, 60, 60));
  cv::line(canvas,
           {kGap, top + highlight_row},
           {kGap + kPanel - 1, top + highlight_row},
           cv::Scalar(0, 200, 255));
  const double y_max = 1.1 * std::max(row.white, best);
  auto to_y = [&](double value) {
    return top + kPanel - 1 - int(std::clamp(value / y_max, 0.0, 1.0) * (kPanel - 1));
  };
  std::vector<cv::Point> fitted_line;
  for (int u = 0; u < kPanel; ++u) {
    const cv::Point p = row.ImagePixel(u, highlight_row);
    if (!row.InImage(p)) continue;
    const auto n = SphereNormalAt(row.c, p.x + 0.5, p.y + 0.5);
    if (!n) continue;
    const double measured = Luma(row.Measured(p));
    cv::circle(canvas, {plot_x + u, to_y(measured)}, 1, cv::Scalar(230, 230, 230), cv::FILLED);
    fitted_line.push_back(
        {plot_x + u, to_y(Luma(ShadeMaterial(m, *n, row.l, Eigen::Vector3d::Ones())))});
  }
  if (fitted_line.size() > 1)
    cv::polylines(canvas, fitted_line, false, cv::Scalar(0, 160, 255), 1, cv::LINE_AA);
  Label(canvas, "dots measured, line fitted", {plot_x + 4, top + 14}, 0.38);
}

// One observation's row of five panels, titled, with the image's name.
void DrawRow(cv::Mat& canvas,
             const Observation& o,
             const FitResult& result,
             const PixelSelection& selection,
             int top) {
  const char* titles[] = {
      "input", "fitted", "residual (input - fit)", "pixels used", "row through highlight"};
  for (int p = 0; p < kPanels; ++p) Label(canvas, titles[p], {PanelLeft(p), top - 3}, 0.42);
  ReportRow row(o, top);
  const std::optional<double> white = Exposure(row);
  if (!white) return;
  row.white = *white;
  const double scale = 3.0 * std::max(result.rmse, 1e-9);  // residual color scale: +-3 rmse
  const auto [highlight_row, best] =
      DrawImagePanels(canvas, row, result.material, selection, scale);
  DrawColorScale(canvas, top, scale);
  DrawProfile(canvas, row, result.material, highlight_row, best);
  const std::string name = o.label.substr(o.label.find_last_of('/') + 1);
  Label(canvas, name, {kGap + 3, top + kPanel - 6}, 0.4);
}

// One picture: the header (with `note` after the summary), then a row per
// observation.
void WritePage(const std::string& path,
               const std::vector<Observation>& observations,
               const FitResult& result,
               const PixelSelection& selection,
               const std::string& note) {
  const int rows = int(observations.size());
  const int width = kPanels * kPanel + (kPanels + 1) * kGap;
  const std::vector<std::string> header = HeaderLines(result, note);
  const int header_height = 8 + kHeaderLine * int(header.size());
  const int height = header_height + rows * (kPanel + kRowExtra) + kGap;
  cv::Mat canvas(height, width, CV_8UC3, kBackground);
  for (size_t k = 0; k < header.size(); ++k)
    Label(canvas, header[k], {kGap, 19 + kHeaderLine * int(k)}, 0.5);
  for (int k = 0; k < rows; ++k)
    DrawRow(
        canvas, observations[k], result, selection, header_height + k * (kPanel + kRowExtra) + 16);
  // OpenCV draws BGR; the writer takes RGB.
  cv::Mat rgb;
  cv::cvtColor(canvas, rgb, cv::COLOR_BGR2RGB);
  std::vector<uint8_t> bytes(rgb.data, rgb.data + rgb.total() * 3);
  WriteDisplayImage(path, width, height, bytes);
}

}  // namespace

void WriteFitReport(const std::string& path,
                    const std::vector<Observation>& observations,
                    const FitResult& result,
                    const PixelSelection& selection,
                    int max_rows) {
  const int rows = std::min<int>(max_rows, int(observations.size()));
  WritePage(path,
            {observations.begin(), observations.begin() + rows},
            result,
            selection,
            rows < int(observations.size()) ? ", first images only" : "");
}

std::vector<std::string> WriteFitReportPages(const std::string& path,
                                             const std::vector<Observation>& observations,
                                             const FitResult& result,
                                             const PixelSelection& selection,
                                             int rows_per_page) {
  const int count = int(observations.size());
  const int pages = std::max(1, (count + rows_per_page - 1) / rows_per_page);
  std::vector<std::string> written;
  for (int page = 0; page < pages; ++page) {
    const int first = page * rows_per_page;
    const int last = std::min(count, first + rows_per_page);
    const std::string shown =
        last - first == 1 ? "image " + std::to_string(last)
                          : "images " + std::to_string(first + 1) + "-" + std::to_string(last);
    const std::string note = pages == 1 ? ""
                                        : ", page " + std::to_string(page + 1) + " of " +
                                              std::to_string(pages) + ": " + shown;
    written.push_back(ReportPagePath(path, page + 1));
    WritePage(written.back(),
              {observations.begin() + first, observations.begin() + last},
              result,
              selection,
              note);
  }
  return written;
}

std::string ReportPagePath(const std::string& path, int page) {
  if (page == 1) return path;
  const std::filesystem::path p(path);
  return (p.parent_path() /
          (p.stem().string() + "." + std::to_string(page) + p.extension().string()))
      .string();
}

}  // namespace ctfit
