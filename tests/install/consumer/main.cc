// Render a sphere of a known material, fit it back, print the result: the
// library example of docs/library.md, built against an installed ctfit.
#include <cstdio>

#include "ctfit/fit/fit_material.h"
#include "ctfit/render/render_sphere.h"

int main() {
  ctfit::Material truth;
  truth.m = 0.25, truth.eta = 1.6, truth.ks.setConstant(0.4), truth.kd = {0.5, 0.3, 0.2};
  ctfit::RenderOptions scene;  // 256 x 256, sphere in the middle, light (0.3, 0.4, 1)
  ctfit::Observation picture;
  picture.image = std::make_shared<ctfit::Image>(ctfit::RenderSphere(truth, scene));
  picture.sphere = scene.circle;
  picture.light = scene.light;
  const ctfit::FitResult fit = ctfit::FitMaterial({picture}, ctfit::FitOptions{});
  const ctfit::Material& m = fit.material;
  std::printf("m %.4f eta %.4f ks %.4f kd %.4f %.4f %.4f (sigma m %.2g), %d iterations\n", m.m, m.eta, m.ks.x(),
              m.kd.x(), m.kd.y(), m.kd.z(), fit.sigma[ctfit::kParamM], fit.iterations);
  return std::abs(m.m - truth.m) < 1e-3 && std::abs(m.eta - truth.eta) < 1e-2 ? 0 : 1;
}
