// How well a material predicts pictures it may not have been fitted to: its
// residuals against held-out observations (prediction.h).
#include "ctfit/fit/prediction.h"

#include <cmath>
#include <stdexcept>

#include "ctfit/fit/parameterization.h"
#include "ctfit/fit/pixel_block_residual.h"

namespace ctfit {

PredictionError EvaluatePrediction(const std::vector<Observation>& observations,
                                   const Material& material,
                                   const PixelSelection& selection) {
  material.Check();
  PredictionError out;
  double sum_r2 = 0.0, sum_i2 = 0.0;
  const Parameterization identity(1.0, false, false, false, material.model);
  const MaterialVector p = material.ToVector();
  for (size_t k = 0; k < observations.size(); ++k) {
    PixelSamples s = SelectPixels(observations[k], int(k), selection);
    AddPixelFootprints(observations[k], material, selection, &s);
    if (s.size() == 0) continue;
    std::vector<double> r(3 * s.size());
    VisitModel(material.model, [&](auto model) {
      using Model = decltype(model);
      const PixelBlockResidualT<Model> residual(
          {&s, 0, s.size(), material.fresnel_angle, identity});
      residual(p.data(), r.data());
    });
    for (size_t i = 0; i < r.size(); ++i) {
      sum_r2 += r[i] * r[i];
      sum_i2 += s.value[i] * s.value[i];
    }
    out.pixels += s.size();
  }
  if (out.pixels == 0) throw std::invalid_argument("no usable pixels to predict");
  out.rmse = std::sqrt(sum_r2 / (3.0 * double(out.pixels)));
  out.relative_rmse = sum_i2 > 0 ? std::sqrt(sum_r2 / sum_i2) : 0.0;
  return out;
}

}  // namespace ctfit
