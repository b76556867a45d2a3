#pragma once
// Robust losses for speckle, dust and interreflections (--loss).
//
// Ceres applies a LossFunction to a whole residual block, and ctfit's blocks
// hold a few hundred pixels (pixel_block_residual.h), so a Ceres loss would
// down-weight a whole block at once. Instead each pixel residual r is
// replaced by
//   r' = sign(r) sqrt(rho(r^2)),
// so that sum r'^2 = sum rho(r^2), the robust cost, and Gauss-Newton on r'
// is iteratively reweighted least squares. rho is Ceres' definition with
// scale a (ceres/loss_function.h):
//   huber:  rho(s) = s                     for s <= a^2
//                  = 2 a sqrt(s) - a^2     otherwise
//   cauchy: rho(s) = a^2 log(1 + s / a^2)
// Both have r' = r + O(r^3) near 0, so small residuals are unchanged, and a
// continuous derivative everywhere. a is in the pixels' units (linear
// intensity divided by the light's intensity).

#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>

#include "ctfit/util/enum_names.h"

namespace ctfit {

enum class LossKind { kNone, kHuber, kCauchy };

struct RobustLoss {
  LossKind kind = LossKind::kNone;
  double scale = 0.02;

  // Throws std::invalid_argument unless the scale is finite and > 0.
  void Check() const {
    if (kind != LossKind::kNone && !(std::isfinite(scale) && scale > 0.0)) {
      throw std::invalid_argument("loss scale must be finite and > 0");
    }
  }

  template <typename T>
  T Apply(const T& r) const {
    using std::abs;
    using std::log1p;
    using std::sqrt;
    switch (kind) {
      case LossKind::kNone:
        return r;
      case LossKind::kHuber: {
        const double a = scale;
        if (abs(r) <= T(a)) return r;
        const T magnitude = sqrt(T(2.0 * a) * abs(r) - T(a * a));
        return r < T(0.0) ? -magnitude : magnitude;
      }
      case LossKind::kCauchy: {
        // r' = r sqrt(log1p(x) / x), x = r^2 / a^2; the ratio -> 1 - x/2 at 0.
        const T x = r * r / T(scale * scale);
        const T ratio = x < T(1e-8) ? T(1.0) - T(0.5) * x : log1p(x) / x;
        return r * sqrt(ratio);
      }
    }
    return r;
  }
};

inline constexpr EnumName<LossKind> kLossKinds[] = {
    {LossKind::kNone, "none"}, {LossKind::kHuber, "huber"}, {LossKind::kCauchy, "cauchy"}};

// "none", "huber", "cauchy"; throws std::invalid_argument otherwise.
inline LossKind ParseLossKind(const std::string& name) {
  if (const std::optional<LossKind> kind = ValueOf(name, kLossKinds)) return *kind;
  throw std::invalid_argument("unknown loss '" + name + "' (none, huber, cauchy)");
}

inline const char* LossKindName(LossKind kind) { return NameOf(kind, kLossKinds); }

}  // namespace ctfit
