// What the fitted material says about the pixels (fit_state.h): the specular
// term's share of the light sent to the camera, and the highlight's core, for
// the warnings on its resolution and exposure.
#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>

#include "ctfit/fit/initialize.h"
#include "ctfit/geometry/sphere.h"
#include "ctfit/image/color.h"
#include "fit_state.h"

namespace ctfit::fit_internal {

void DiagnoseHighlight(FitState* st) {
  FitResult& result = st->result;
  const Material& fitted = result.material;
  const double kd_luminance = Rec709Luminance(fitted.kd.x(), fitted.kd.y(), fitted.kd.z());
  const MaterialVector slots = fitted.ToVector();
  const double tan_core = fitted.m;
  double specular = 0.0, diffuse = 0.0;
  for (const PixelSamples& s : st->samples) {
    // Per observation, not per pixel: its light and half vector.
    const Eigen::Vector3d& l = st->lights[size_t(s.observation)];
    const Eigen::Vector3d h = (l + kViewDirection).normalized();
    const Circle& circle = st->observations[size_t(s.observation)].sphere;
    result.highlight_width_px =
        std::max(result.highlight_width_px, 2.0 * fitted.m * circle.radius_px * h.z());
    for (size_t i = 0; i < s.size(); ++i) {
      const Eigen::Vector3d n(s.nx[i], s.ny[i], s.nz[i]);
      const ShadingCosines<double> c{n.dot(l), n.z(), n.dot(h), h.z()};
      const double w = s.Weight(i);
      const ShadingTerms terms = MaterialTerms(fitted, slots, c);
      specular += w * Rec709Luminance(terms.specular.x(), terms.specular.y(), terms.specular.z());
      diffuse += w * kd_luminance * terms.diffuse;
      if (c.n_dot_h <= 0 ||
          std::sqrt(std::max(0.0, 1 - c.n_dot_h * c.n_dot_h)) >= tan_core * c.n_dot_h)
        continue;
      ++result.highlight_pixels;
      result.highlight_saturated += s.censored[i];
    }
  }
  result.specular_fraction = specular + diffuse > 0 ? specular / (specular + diffuse) : 0.0;
}

// An image decoded with the wrong transfer function (a linear file read as
// sRGB, or an sRGB one read as linear) is the true values through a power
// of about 2.2 or 1/2.2, which no material reproduces: the fit bends its
// parameters and keeps a residual that follows the brightness. So run the
// start's grid scan (every (m, eta) cell with its best linear weights,
// initialize.h) twice: on the pixels as decoded, and on the same file values
// decoded the other way. The ratio of the two best relative RMS residuals
// says which decoding the model explains. Only integer files carry an
// encoding to swap; float files are linear.
void DiagnoseToneCurve(FitState* st) {
  FitResult& result = st->result;
  // The values decoded the other way, one vector per sample set.
  std::vector<std::vector<double>> other;
  double vv = 0.0, vv_other = 0.0;
  size_t n = 0;
  for (const PixelSamples& s : st->samples) {
    const Observation& o = st->observations[size_t(s.observation)];
    if (!o.image || o.image->source_format == PixelFormat::kFloat ||
        o.image->source_format == PixelFormat::kHalf)
      return;
    const bool srgb = o.image->decoded_as == Colorspace::kSrgb;
    std::vector<double>& values = other.emplace_back(s.value.size());
    for (size_t i = 0; i < s.size(); ++i) {
      for (int ch = 0; ch < 3; ++ch) {
        // The file's value (before the light's intensity was divided out),
        // decoded the other way.
        const double v = s.value[3 * i + size_t(ch)];
        const double intensity = o.intensity[ch], file = v * intensity;
        vv += v * v;
        const double swapped = (srgb ? LinearToSrgb(file) : SrgbToLinear(file)) / intensity;
        values[3 * i + size_t(ch)] = swapped;
        vv_other += swapped * swapped;
      }
      n += !s.censored[i];
    }
  }
  constexpr size_t kMinTonePixels = 200;
  if (n < kMinTonePixels || !(vv > 0 && vv_other > 0)) return;
  // Both scans on the same pixels (the subsample the decoded values choose),
  // so that their sums compare and the second takes the first's lobe table.
  std::vector<std::vector<uint32_t>> kept;
  std::vector<PixelSamples> scanned = Subsample(st->samples, kScanPixels, &kept);
  // Under the start's held values this scan is the start's own.
  const double decoded_sse = st->start_scan && st->start_scan->fixed == st->fixed
                                 ? st->start_scan->sse
                                 : GridScan(scanned,
                                            st->fixed,
                                            st->options.fresnel_angle,
                                            st->colored,
                                            st->options.model,
                                            &st->scan_lobes)
                                       .sse;
  for (size_t k = 0; k < scanned.size(); ++k) {
    for (size_t j = 0; j < kept[k].size(); ++j)
      for (size_t ch = 0; ch < 3; ++ch)
        scanned[k].value[3 * j + ch] = other[k][3 * size_t(kept[k][j]) + ch];
  }
  const GridScanResult swapped = GridScan(scanned,
                                          st->fixed,
                                          st->options.fresnel_angle,
                                          st->colored,
                                          st->options.model,
                                          &st->scan_lobes);
  if (!(swapped.sse > 0)) return;
  // The same pixels: the two sums compare.
  result.tone_ratio = std::sqrt((decoded_sse / vv) / (swapped.sse / vv_other));
  result.tone_pixels = n;
}

}  // namespace ctfit::fit_internal
