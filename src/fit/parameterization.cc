// The optimiser's variables and their map to the model's slots, with the
// map's Jacobian and bounds (parameterization.h).
#include "ctfit/fit/parameterization.h"

#include <ceres/jet.h>

namespace ctfit {

MaterialVector Parameterization::ToMaterial(const MaterialVector& x) const {
  MaterialVector p;
  ToMaterial(x.data(), p.data());
  return p;
}

MaterialVector Parameterization::FromMaterial(const MaterialVector& p) const {
  MaterialVector x = p;
  if (eta_as_r_) x[kParamEta] = EtaToR(p[kParamEta]);
  if (ks_as_amplitude_) {
    const double f = ReferenceFresnel(p[kParamEta]);
    for (int c = 0; c < 3; ++c) x[KsParameter(c)] = p[KsParameter(c)] * f;
    if (two_lobes()) x[kParamKs2] = p[kParamKs2] * f;
  }
  return x;
}

Eigen::Matrix<double, kNumMaterialParameters, kNumMaterialParameters> Parameterization::Jacobian(
    const MaterialVector& x) const {
  using Jet = ceres::Jet<double, kNumMaterialParameters>;
  Jet xj[kNumMaterialParameters], pj[kNumMaterialParameters];
  for (int i = 0; i < kNumMaterialParameters; ++i) xj[i] = Jet(x[i], i);
  ToMaterial(xj, pj);
  Eigen::Matrix<double, kNumMaterialParameters, kNumMaterialParameters> j;
  for (int i = 0; i < kNumMaterialParameters; ++i) j.row(i) = pj[i].v.transpose();
  return j;
}

double Parameterization::LowerBound(int i) const {
  if (i == kParamEta && eta_as_r_) return EtaToR(kMinEta);
  return MaterialLowerBound(i, model_);  // A >= 0 as ks >= 0
}

double Parameterization::UpperBound(int i) const {
  if (i == kParamEta && eta_as_r_) return EtaToR(kMaxEta);
  return MaterialUpperBound(i, model_);
}

}  // namespace ctfit
