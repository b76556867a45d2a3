#pragma once
// What a reflectance model provides so that ctfit can render it and fit it: the
// interface every model in include/ctfit/brdf/ satisfies (docs/architecture.md,
// "Adding a model"). The renderer, the start, both residuals, the covariance and
// the JSON take the model's parameters and pixel value from here.
//
// A model is a struct with only static members:
//   kName                     its name in the JSON (model.name)
//   kNumParameters            the slots of its parameter vector
//   Parameter(slot)           a ParameterInfo: name, domain [lower, upper]
//   kNumBasis                 how many basis terms its pixel value sums
//   Settings                  the convention choices that are not parameters
//   Basis<T>(cosines, p, s)   the basis terms b_k(cosines; nonlinear slots of
//                             p), templated on the scalar (double, ceres::Jet)
//   OffsetSlot(c)             channel c's additive slot (ambient)
//   BasisSlot(k, c, per_ch)   the slot that weights basis term k in channel c
//   DependsOnNonlinear(k)     whether b_k depends on the nonlinear slots
//   LinearInNormal(k)         whether b_k is linear in the normal (so a block
//                             of pixels' mean is b_k of the mean normal)
// and its value in channel c, in the units of the light's intensity, is
//   I_c = p[OffsetSlot(c)] + sum_k p[BasisSlot(k, c)] b_k.
// The slots that appear in no BasisSlot/OffsetSlot are the nonlinear ones; the
// form lets the fitter solve the linear weights in closed form in its start
// and differentiate only the basis (fast_pixel_block_residual.h).

#include <array>

namespace ctfit {

// One slot of a model's parameter vector.
struct ParameterInfo {
  const char* name;  // as the JSON and --fix name it
  double lower;      // the domain the fitter keeps it in
  double upper;      // +inf where unbounded
};

// I_c for a model's basis terms b and parameter vector p (any scalar types).
template <typename Model, typename T, typename P>
T ModelChannel(const std::array<T, Model::kNumBasis>& b, const P* p, int c, bool per_channel) {
  T value = T(p[Model::OffsetSlot(c)]);
  for (int k = 0; k < Model::kNumBasis; ++k)
    value += T(p[Model::BasisSlot(k, c, per_channel)]) * b[k];
  return value;
}

}  // namespace ctfit
