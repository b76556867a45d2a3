// What the fitted material says about the pixels (fit_state.h): the specular
// term's share of the light sent to the camera, and the highlight's core, for
// the warnings on its resolution and exposure.
#include <algorithm>
#include <cmath>

#include "ctfit/geometry/sphere.h"
#include "ctfit/image/color.h"
#include "fit_state.h"

namespace ctfit::fit_internal {

void DiagnoseHighlight(FitState* st) {
  FitResult& result = st->result;
  const Material& fitted = result.material;
  const double kd_luminance = Rec709Luminance(fitted.kd.x(), fitted.kd.y(), fitted.kd.z());
  const double ks_luminance = fitted.ks_luminance();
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
      const std::array<double, 2> basis = MaterialBasis(fitted, c);
      specular += w * ks_luminance * basis[1];
      diffuse += w * kd_luminance * basis[0];
      if (c.n_dot_h <= 0 ||
          std::sqrt(std::max(0.0, 1 - c.n_dot_h * c.n_dot_h)) >= tan_core * c.n_dot_h)
        continue;
      ++result.highlight_pixels;
      result.highlight_saturated += s.censored[i];
    }
  }
  result.specular_fraction = specular + diffuse > 0 ? specular / (specular + diffuse) : 0.0;
}

}  // namespace ctfit::fit_internal
