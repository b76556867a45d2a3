// The cost of the export conversions every fit's JSON carries (its
// `exports` block: four targets, export/export_conversions.h) against the
// number of lights they are judged under, beside a fit of a 256 px sphere
// for scale. Minimum of 3 runs each; the ratio column is conversion time
// over that fit's time.
//
// Usage: export_bench
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>

#include "../tests/support/test_scenes.h"
#include "ctfit/export/export_conversions.h"
#include "ctfit/fit/fit_material.h"

namespace {
using Clock = std::chrono::steady_clock;

double MinSeconds(const std::function<void()>& f) {
  double best = 1e30;
  for (int k = 0; k < 3; ++k) {
    const Clock::time_point t0 = Clock::now();
    f();
    best = std::min(best, std::chrono::duration<double>(Clock::now() - t0).count());
  }
  return best;
}

// `count` lights spread over the hemisphere toward the camera, 20-60 degrees off it.
std::vector<Eigen::Vector3d> Lights(int count) {
  std::vector<Eigen::Vector3d> out;
  for (int k = 0; k < count; ++k) {
    const double polar = (20 + 40.0 * k / std::max(1, count - 1)) * M_PI / 180;
    const double azimuth = 2.39996 * k;  // golden angle
    out.push_back({std::sin(polar) * std::cos(azimuth),
                   std::sin(polar) * std::sin(azimuth),
                   std::cos(polar)});
  }
  return out;
}
}  // namespace

int main() {
  using namespace ctfit;
  const Material plastic = testing::MakeMaterial(0.2, 1.5, 0.3, {0.5, 0.3, 0.2});
  RenderOptions o;
  o.width = o.height = 256;
  o.circle = {128, 128, 102};
  o.light = {0.3, 0.4, 1};
  const Observation obs = testing::RenderObservation(plastic, o);
  const double fit = MinSeconds([&] { FitMaterial({obs}, {}); });
  std::printf("fit of a 256 px sphere (all cores): %.3f s\n\n", fit);
  std::printf("%-8s %-22s %10s %8s\n", "lights", "target", "seconds", "/ fit");
  const TargetModel targets[] = {TargetModel::kGltf,
                                 TargetModel::kStandardSurface,
                                 TargetModel::kRoughPlastic,
                                 TargetModel::kBlenderPrincipled};
  const char* names[] = {"gltf", "standard_surface", "mitsuba_roughplastic", "blender_principled"};
  for (int count : {1, 5, 24}) {
    ConversionOptions options;
    options.lights = Lights(count);
    for (int t = 0; t < 4; ++t) {
      const double s = MinSeconds([&] { ConvertMaterial(plastic, targets[t], options); });
      std::printf("%-8d %-22s %10.4f %8.2f\n", count, names[t], s, s / fit);
    }
    const double all = MinSeconds([&] { ConvertForExports(plastic, options); });
    std::printf("%-8d %-22s %10.4f %8.2f\n", count, "all four (threads)", all, all / fit);
  }
  return 0;
}
