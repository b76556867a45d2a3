// Render a sphere of a known material, fit it back, print the result: the
// library example of docs/library.md, built against an installed ctfit.
#include <cmath>
#include <cstdio>

#include "ctfit/fit/fit_material.h"
#include "ctfit/fit/fit_summary.h"
#include "ctfit/render/render_sphere.h"

int main() {
  ctfit::Material truth;
  truth.m = 0.25, truth.eta = 1.6, truth.ks.setConstant(0.4), truth.kd = {0.5, 0.3, 0.2};
  ctfit::RenderOptions scene;  // 256 x 256, sphere in the middle, light (0.3, 0.4, 1)
  ctfit::Observation picture;
  picture.image = std::make_shared<ctfit::Image>(ctfit::RenderSphere(truth, scene));
  picture.sphere = scene.circle;  // exact here; a detected circle brings its covariance
  picture.light = scene.light;    // taken as good to FitOptions::light_sigma_deg (0.5 degrees)
  const ctfit::FitResult fit = ctfit::FitMaterial({picture}, ctfit::FitOptions{});
  // Every parameter with its verdict: one light 0.5 degrees uncertain does not
  // determine eta, so it is held at its prior and ks F(c) is what is measured.
  std::printf("%s\n", ctfit::FitSummary(fit).c_str());
  const double measured = truth.ks.x() * ctfit::FresnelDielectric(fit.reference_cosine, truth.eta);
  return std::abs(fit.material.m - truth.m) < 1e-3 &&
                 std::abs(fit.specular_reflectance.x() - measured) <
                     3 * fit.specular_reflectance_sigma.x()
             ? 0
             : 1;
}
