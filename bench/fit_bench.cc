// Fit speed against image size: renders a sphere (radius 0.4 of the image,
// 8-bit-like noise), fits it, and prints one table row per size.
//
// Columns: used pixels, LM iterations of the final solve, wall seconds of the
// whole fit (selection, grid scan, polish, solve, covariance), ns per pixel
// per iteration, and the time of one pass of the model and its Jacobian over
// the used pixels (the lower bound an iteration cannot beat), so
// iterations x pass shows how much of the fit is the solver's own work.
//
// Usage: fit_bench [--sizes 256,512,1024,2048] [--threads N]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "../tests/support/test_scenes.h"
#include "ctfit/fit/fast_pixel_block_residual.h"
#include "ctfit/fit/fit_material.h"
#include "ctfit/fit/parameterization.h"
#include "ctfit/fit/pixel_block_residual.h"
#include "ctfit/render/render_sphere.h"
#include "ctfit/util/parse.h"

namespace {
using Clock = std::chrono::steady_clock;
double Seconds(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// One evaluation of residuals and Jacobian over every used pixel (or sample
// of `s`), single thread, for the model's fast residual.
double JacobianPassSeconds(const ctfit::PixelSamples& s,
                           ctfit::ModelKind model = ctfit::ModelKind::kCookTorrance) {
  using namespace ctfit;
  const Parameterization param(s.v_dot_h, true, true, false, model);
  Material guess;
  guess.model = model;
  guess.ks2 = 0.1;
  MaterialVector x = param.FromMaterial(guess.ToVector());
  const double* blocks[] = {x.data()};
  std::vector<double> residuals(3 * 256), jac(3 * 256 * kNumMaterialParameters);
  double* jacobians[] = {jac.data()};
  // The residual the fit uses with given lights (fast_pixel_block_residual.h).
  std::vector<std::unique_ptr<ceres::CostFunction>> costs;
  for (size_t b = 0; b < s.size(); b += 256) {
    VisitModel(model, [&](auto m) {
      using Model = decltype(m);
      costs.emplace_back(new FastPixelBlockResidualT<Model>(
          {&s, b, std::min(s.size(), b + 256), FresnelAngle::kIncidence, param}));
    });
  }
  const Clock::time_point t0 = Clock::now();
  for (auto& c : costs) c->Evaluate(blocks, residuals.data(), jacobians);
  return Seconds(t0);
}
double JacobianPassSeconds(const ctfit::Observation& obs) {
  return JacobianPassSeconds(ctfit::SelectPixels(obs, 0, {}));
}

// The models' fast residuals on the same pixels: one pass each, with and
// without pixel footprints (the sub-samples a sharp highlight's pixels
// average), as a ratio to Cook-Torrance's.
void ModelTable() {
  using namespace ctfit;
  const Material truth = Material::Plastic(0.1, 1.6, 0.4, {0.5, 0.3, 0.2}, {0.02, 0.02, 0.02});
  RenderOptions o;
  o.width = o.height = 512;
  o.circle = {256, 256, 0.4 * 512};
  o.light = {-0.4, 0.5, 1.0};
  o.noise_sigma = 0.004;
  const Observation obs = testing::RenderObservation(truth, o);
  PixelSamples point = SelectPixels(obs, 0, {});
  PixelSamples area = point;
  AddPixelFootprints(obs, truth, PixelSelection{}, &area);
  std::printf(
      "\n%-16s %14s %10s %14s %10s\n", "model", "centres ns/px", "ratio", "areas ns/px", "ratio");
  double base_point = 0, base_area = 0;
  for (const ModelKind model :
       {ModelKind::kCookTorrance, ModelKind::kGltfPbr, ModelKind::kCookTorrance2}) {
    double best_point = 1e30, best_area = 1e30;
    for (int rep = 0; rep < 5; ++rep) {
      best_point = std::min(best_point, JacobianPassSeconds(point, model));
      best_area = std::min(best_area, JacobianPassSeconds(area, model));
    }
    const double np = 1e9 * best_point / double(point.size()),
                 na = 1e9 * best_area / double(area.size());
    if (model == ModelKind::kCookTorrance) base_point = np, base_area = na;
    std::printf("%-16s %14.1f %10.2f %14.1f %10.2f\n",
                ModelKindName(model),
                np,
                np / base_point,
                na,
                na / base_area);
  }
}
}  // namespace

int main(int argc, char** argv) {
  using namespace ctfit;
  std::vector<int> sizes = {256, 512, 1024, 2048};
  int threads = 0;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--sizes")) {
      sizes.clear();
      for (double v :
           ParseNumbers(argv[i + 1],
                        std::count(argv[i + 1], argv[i + 1] + std::strlen(argv[i + 1]), ',') + 1,
                        "--sizes"))
        sizes.push_back(int(v));
    } else if (!std::strcmp(argv[i], "--threads")) {
      threads = std::atoi(argv[i + 1]);
    }
  }
  const Material truth = Material::Plastic(0.2, 1.6, 0.4, {0.5, 0.3, 0.2}, {0.02, 0.02, 0.02});
  std::printf("%-8s %10s %6s %9s %14s %12s %10s\n",
              "image",
              "pixels",
              "iters",
              "fit_s",
              "ns/px/iter",
              "jac_pass_ms",
              "iters*pass");
  for (int size : sizes) {
    RenderOptions o;
    o.width = o.height = size;
    o.circle = {size / 2.0, size / 2.0, 0.4 * size};
    o.light = {-0.4, 0.5, 1.0};
    o.noise_sigma = 0.004;
    const Observation obs = testing::RenderObservation(truth, o);
    FitOptions options;
    options.num_threads = threads;
    const Clock::time_point t0 = Clock::now();
    const FitResult r = FitMaterial({obs}, options);
    const double fit_s = Seconds(t0);
    const double pass = JacobianPassSeconds(obs);
    const int iters = std::max(1, r.iterations);
    std::printf("%-8s %10zu %6d %9.3f %14.1f %12.2f %10.3f\n",
                (std::to_string(size) + "^2").c_str(),
                r.pixels,
                r.iterations,
                fit_s,
                1e9 * fit_s / (double(r.pixels) * iters),
                1e3 * pass,
                iters * pass);
    std::fflush(stdout);
  }
  ModelTable();
  return 0;
}
