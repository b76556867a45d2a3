// The fit's residuals per pixel for the report (report_residuals.h).
#include "report_residuals.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "ctfit/fit/parameterization.h"
#include "ctfit/fit/pixel_block_residual.h"
#include "ctfit/fit/pixel_samples.h"
#include "ctfit/image/color.h"

namespace ctfit::report_internal {

float ResidualMap::At(int col, int row) const {
  const int x = col - col0, y = row - row0;
  if (x < 0 || y < 0 || x >= width || y >= height) return std::numeric_limits<float>::quiet_NaN();
  return luminance[size_t(y) * width + x];
}

ResidualMap FitResiduals(const Observation& observation, const Material& material) {
  // Every pixel of the disc: the fit's own record (FitResult::pixel_use)
  // says which of them it used.
  PixelSelection selection;
  selection.rim_fraction = 1.0;
  PixelSamples s = SelectPixels(observation, 0, selection);
  AddPixelFootprints(observation, material, selection, &s);
  std::vector<double> r(3 * s.size());
  // The material's own parameters as the variables (no reparameterisation).
  const Parameterization identity(1.0, false, false, material.colored_specular, material.model);
  const MaterialVector p = material.ToVector();
  if (s.size() > 0) {
    VisitModel(material.model, [&](auto model) {
      using Model = decltype(model);
      const PixelBlockResidualT<Model> residual(
          {&s, 0, s.size(), material.fresnel_angle, identity});
      residual(p.data(), r.data());
    });
  }
  const Circle& c = observation.sphere;
  const Image& img = *observation.image;
  ResidualMap map;
  map.col0 = std::max(0, int(std::floor(c.cx_px - c.radius_px)));
  map.row0 = std::max(0, int(std::floor(c.cy_px - c.radius_px)));
  map.width =
      std::max(0, std::min(img.width - 1, int(std::ceil(c.cx_px + c.radius_px))) - map.col0 + 1);
  map.height =
      std::max(0, std::min(img.height - 1, int(std::ceil(c.cy_px + c.radius_px))) - map.row0 + 1);
  map.luminance.assign(size_t(map.width) * map.height, std::numeric_limits<float>::quiet_NaN());
  for (size_t i = 0; i < s.size(); ++i) {
    const int x = s.col[i] - map.col0, y = s.row[i] - map.row0;
    if (x < 0 || y < 0 || x >= map.width || y >= map.height) continue;
    // The fit's residual is prediction - value; the panel shows input - fit.
    map.luminance[size_t(y) * map.width + x] =
        float(-Rec709Luminance(r[3 * i], r[3 * i + 1], r[3 * i + 2]));
  }
  return map;
}

}  // namespace ctfit::report_internal
