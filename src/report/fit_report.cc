// The fit report picture (fit_report.h): a header of the fit's summary,
// verdicts, warnings and legend, then one row of panels per image, drawn with
// OpenCV.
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

#include "ctfit/image/color.h"
#include "ctfit/image/image_io.h"
#include "report_drawing.h"
#include "report_header.h"
#include "report_residuals.h"

namespace ctfit {
namespace {

using report_internal::HeaderLines;
using report_internal::kBackground;
using report_internal::TextWidth;

constexpr int kPanels = 6;   // input, fitted, residual, pixels used, profile, light
constexpr int kPanel = 240;  // panel side, px
constexpr int kGap = 8;
constexpr int kWidth = kPanels * kPanel + (kPanels + 1) * kGap;  // canvas, px
constexpr int kHeaderLine = 20;                                  // px per header line
constexpr double kHeaderScale = report_internal::kHeaderScale;
constexpr int kRowExtra = 44;  // title above, color scale and labels below a panel row

double Luma(const float* p) { return Rec709Luminance(p); }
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

// A label no wider than a panel.
void Label(cv::Mat& m, const std::string& text, cv::Point at, double scale = 0.45) {
  report_internal::Label(m, text, at, scale, kPanel - 4);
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
// The residual is the fit's own (`residuals`) over the pixels its record
// (`use`) says it used; without a record, over the whole disc, and the
// pixels-used panel blank. Returns the panel row where the fitted luminance
// peaks, and that peak.
std::pair<int, double> DrawImagePanels(cv::Mat& canvas,
                                       const ReportRow& row,
                                       const Material& m,
                                       const PixelUseMap* use,
                                       const report_internal::ResidualMap& residuals,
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
      const PixelUse how = use ? use->At(p.x, p.y) : PixelUse::kBackground;
      canvas.at<cv::Vec3b>(row.top + v, PanelLeft(3) + u) = report_internal::PixelUseColor(how);
      const auto n = SphereNormalAt(row.c, p.x + 0.5, p.y + 0.5);
      if (!n || !in_image) continue;
      const Eigen::Vector3d fitted = ShadeMaterial(m, *n, row.l, Eigen::Vector3d::Ones());
      canvas.at<cv::Vec3b>(row.top + v, PanelLeft(1) + u) = Srgb(fitted, row.white);
      if (Luma(fitted) > best) {
        best = Luma(fitted);
        highlight_row = v;
      }
      const bool used = use ? (how == PixelUse::kUsed || how == PixelUse::kCensored) : true;
      // A lower bound the fit predicts brighter than its clipped value
      // agrees with it: its residual is 0 (pixel_block_residual.h).
      const double residual = residuals.At(p.x, p.y);
      canvas.at<cv::Vec3b>(row.top + v, PanelLeft(2) + u) =
          !used || !std::isfinite(residual) ? cv::Vec3b(70, 70, 70) : Diverging(residual / scale);
    }
  }
  return {highlight_row, best};
}

// The residual's color scale under its panel, its end labels measured so
// that neither runs into the other or the next panel, and the pixels-used
// counts under that panel.
void DrawScaleAndCounts(cv::Mat& canvas, int top, double scale, const PixelUseMap* use) {
  const int bar_y = top + kPanel + 3;
  for (int u = 0; u < kPanel; ++u) {
    const cv::Vec3b color = Diverging(2.0 * (u + 0.5) / kPanel - 1.0);
    cv::line(canvas, {PanelLeft(2) + u, bar_y}, {PanelLeft(2) + u, bar_y + 5}, cv::Scalar(color));
  }
  constexpr double kSmall = 0.38;
  char low[32], high[32];
  std::snprintf(low, sizeof(low), "-%.2g", scale);
  std::snprintf(high, sizeof(high), "+%.2g", scale);
  const std::string middle = "linear, per unit light";
  Label(canvas, low, {PanelLeft(2), bar_y + 16}, kSmall);
  Label(canvas, high, {PanelLeft(2) + kPanel - TextWidth(high, kSmall), bar_y + 16}, kSmall);
  const int free_px = kPanel - TextWidth(low, kSmall) - TextWidth(high, kSmall) - 16;
  if (TextWidth(middle, kSmall) <= free_px)
    Label(canvas,
          middle,
          {PanelLeft(2) + (kPanel - TextWidth(middle, kSmall)) / 2, bar_y + 16},
          kSmall);
  std::string counts = "selection not recorded";
  if (use) {
    const size_t left_out = use->Count(PixelUse::kSaturated) + use->Count(PixelUse::kMasked) +
                            use->Count(PixelUse::kNonFinite) + use->Count(PixelUse::kRim) +
                            use->Count(PixelUse::kUnsampled);
    counts = std::to_string(use->Count(PixelUse::kUsed)) + " used, " +
             std::to_string(use->Count(PixelUse::kCensored)) + " bounds, " +
             std::to_string(left_out) + " left out";
  }
  Label(canvas, counts, {PanelLeft(3), bar_y + 12}, kSmall);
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

// What a page draws: every observation (for the light plot's context), the
// fit, and which of the observations are its rows.
struct Page {
  const std::vector<Observation>& observations;
  const FitResult& result;
  int first = 0, last = 0;  // rows: observations [first, last)
  bool fit_light = false;
};

// Observation k's light panel: its light among all the fit's lights.
void DrawLight(cv::Mat& canvas, const Page& page, int k, int top) {
  const Observation& o = page.observations[size_t(k)];
  std::vector<Eigen::Vector3d> others;
  for (size_t j = 0; j < page.observations.size(); ++j)
    if (int(j) != k) others.push_back(page.observations[j].light.normalized());
  const std::optional<Eigen::Vector3d> fitted =
      page.fit_light ? std::optional<Eigen::Vector3d>(o.light.normalized()) : std::nullopt;
  const std::optional<Eigen::Vector3d> given =
      page.fit_light ? o.given_light : std::optional<Eigen::Vector3d>(o.light.normalized());
  const cv::Rect box(PanelLeft(5), top, kPanel, kPanel);
  cv::rectangle(canvas, box, cv::Scalar(60, 60, 60));
  report_internal::DrawLightPlot(canvas, box, others, fitted, given);
}

// Observation k's row of panels, titled, with the image's name.
void DrawRow(cv::Mat& canvas, const Page& page, int k, int top) {
  const char* titles[] = {"input",
                          "fitted",
                          "residual (input - fit)",
                          "pixels used (legend above)",
                          "row through highlight",
                          page.fit_light ? "light: fitted vs given" : "light: given"};
  for (int p = 0; p < kPanels; ++p) Label(canvas, titles[p], {PanelLeft(p), top - 3}, 0.42);
  const Observation& o = page.observations[size_t(k)];
  DrawLight(canvas, page, k, top);
  ReportRow row(o, top);
  const std::optional<double> white = Exposure(row);
  if (!white) return;
  row.white = *white;
  const FitResult& result = page.result;
  const PixelUseMap* use =
      size_t(k) < result.pixel_use.size() ? &result.pixel_use[size_t(k)] : nullptr;
  const double scale = 3.0 * std::max(result.rmse, 1e-9);  // residual color scale: +-3 rmse
  const auto [highlight_row, best] = DrawImagePanels(
      canvas, row, result.material, use, report_internal::FitResiduals(o, result.material), scale);
  DrawScaleAndCounts(canvas, top, scale, use);
  DrawProfile(canvas, row, result.material, highlight_row, best);
  const std::string name = o.label.substr(o.label.find_last_of('/') + 1);
  Label(canvas, name, {kGap + 3, top + kPanel - 6}, 0.4);
}

// One picture: the header (with `note` after the outcome), the legend, then
// a row per observation of the page.
void WritePage(const std::string& path, const Page& page, const std::string& note) {
  const int rows = page.last - page.first;
  const std::vector<std::string> header = HeaderLines(page.result, note, kWidth - 2 * kGap);
  constexpr double kLegendScale = 0.42;
  const int legend_top = 8 + kHeaderLine * int(header.size());
  const int legend_left = kGap + TextWidth("pixels used:", kLegendScale) + 8;
  const int legend_height =
      report_internal::PixelUseLegendHeight(kWidth - legend_left - kGap, kLegendScale);
  const int header_height = legend_top + legend_height + 8;
  const int height = header_height + rows * (kPanel + kRowExtra) + kGap;
  cv::Mat canvas(height, kWidth, CV_8UC3, kBackground);
  for (size_t k = 0; k < header.size(); ++k) {
    report_internal::Label(
        canvas, header[k], {kGap, 19 + kHeaderLine * int(k)}, kHeaderScale, kWidth - 2 * kGap);
  }
  report_internal::Label(
      canvas, "pixels used:", {kGap, legend_top + 12}, kLegendScale, legend_left - kGap);
  report_internal::DrawPixelUseLegend(
      canvas, {legend_left, legend_top}, kWidth - legend_left - kGap, kLegendScale);
  for (int k = page.first; k < page.last; ++k)
    DrawRow(canvas, page, k, header_height + (k - page.first) * (kPanel + kRowExtra) + 16);
  // OpenCV draws BGR; the writer takes RGB.
  cv::Mat rgb;
  cv::cvtColor(canvas, rgb, cv::COLOR_BGR2RGB);
  std::vector<uint8_t> bytes(rgb.data, rgb.data + rgb.total() * 3);
  WriteDisplayImage(path, kWidth, height, bytes);
}

}  // namespace

std::vector<std::string> FitReportHeader(const FitResult& result) {
  return HeaderLines(result, "", kWidth - 2 * kGap);
}

std::vector<std::string> WriteFitReportPages(const std::string& path,
                                             const std::vector<Observation>& observations,
                                             const FitResult& result,
                                             int rows_per_page) {
  if (rows_per_page < 1)
    throw std::invalid_argument("a report page needs at least one row, not " +
                                std::to_string(rows_per_page));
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
                                        : "; page " + std::to_string(page + 1) + " of " +
                                              std::to_string(pages) + ": " + shown + " of " +
                                              std::to_string(count);
    written.push_back(ReportPagePath(path, page + 1));
    WritePage(
        written.back(), {observations, result, first, last, !result.light_sigma_deg.empty()}, note);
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
