// The pixels a fit uses: selection inside the circle, saturation, footprints
// and aggregation into blocks (pixel_samples.h).
#include "ctfit/fit/pixel_samples.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "block_aggregation.h"
#include "ctfit/brdf/cook_torrance.h"
#include "ctfit/brdf/models.h"
#include "ctfit/material/material.h"
#include "ctfit/util/enum_names.h"
#include "ctfit/util/huge_pages.h"
#include "selection_disc.h"

namespace ctfit {

PixelSamples SelectPixels(const Observation& observation,
                          int observation_index,
                          const PixelSelection& selection) {
  observation.Check();
  const Circle& circle = observation.sphere;
  const Eigen::Vector3d l = NormalizedDirection(observation.light, "light");
  PixelSamples out;
  out.observation = observation_index;
  const ShadingCosines<double> at_centre =
      ComputeShadingCosines<double>(kViewDirection, l, kViewDirection);
  out.v_dot_h = at_centre.v_dot_h;
  const Eigen::Vector3d h = (l + kViewDirection).normalized();

  const fit_internal::SelectionDisc disc(observation, selection);
  if (disc.empty()) return out;
  // Reserve once: a 24 MP photo selects about 7M pixels, and growing ten
  // arrays by doubling spent most of the selection in copies and page faults.
  const double reach = circle.radius_px * selection.rim_fraction;
  const size_t expected = size_t(M_PI * reach * reach) + size_t(8 * reach) + 16;
  for (auto* v : {&out.nx, &out.ny, &out.nz, &out.n_dot_l, &out.n_dot_h})
    ReserveOnHugePages(v, expected);
  ReserveOnHugePages(&out.col, expected);
  ReserveOnHugePages(&out.row, expected);
  ReserveOnHugePages(&out.value, 3 * expected);
  ReserveOnHugePages(&out.censored, expected);
  const Eigen::Vector3d& intensity = observation.intensity;
  for (int row = disc.row0(); row <= disc.row1(); ++row) {
    int first, last;
    if (!disc.Columns(row, &first, &last)) continue;
    for (int col = first; col <= last; ++col) {
      fit_internal::SelectionDisc::Pixel p;
      if (!disc.Take(col, row, &p)) continue;
      const Eigen::Vector3d n(p.nx, p.ny, p.nz);
      const double value[3] = {
          p.rgb[0] / intensity[0], p.rgb[1] / intensity[1], p.rgb[2] / intensity[2]};
      fit_internal::PushSample(&out, col, row, n, n.dot(l), h, value, p.saturated);
    }
  }
  return out;
}

namespace {

// The normals at a pixel's k x k sub-sample points (col + (i + 0.5)/k,
// row + (j + 0.5)/k); false if one of them lies outside the circle.
bool SubSampleNormals(
    const Circle& circle, int col, int row, int k, std::vector<Eigen::Vector3d>* normals) {
  normals->resize(size_t(k) * k);
  for (int sy = 0; sy < k; ++sy) {
    for (int sx = 0; sx < k; ++sx) {
      const auto n = SphereNormalAt(circle, col + (sx + 0.5) / k, row + (sy + 0.5) / k);
      if (!n) return false;
      (*normals)[size_t(sy) * k + sx] = *n;
    }
  }
  return true;
}

// The mean of max(L, 0) over the pixel's square, L = a + b u + c v linear in
// the offsets u, v in [-1/2, 1/2] from its centre: exactly (the mixed second
// difference of max(L, 0)^3 / 6 over the square's corners, / (b c)), or by
// the k x k midpoint grid. Both are even in b and in c.
double RampMeanOverSquare(double a, double b, double c) {
  b = std::abs(b);
  c = std::abs(c);
  if (c > b) std::swap(b, c);
  auto cube = [](double t) { return t > 0 ? t * t * t / 6.0 : 0.0; };
  auto square = [](double t) { return t > 0 ? t * t / 2.0 : 0.0; };
  if (!(b > 1e-12)) return std::max(a, 0.0);
  // Nearly one-dimensional: the corner formula would cancel; the v term
  // changes the mean by O(c^2 / b), below 1e-8 b here.
  if (c < 1e-4 * b) return (square(a + b / 2) - square(a - b / 2)) / b;
  return (cube(a + b / 2 + c / 2) - cube(a + b / 2 - c / 2) - cube(a - b / 2 + c / 2) +
          cube(a - b / 2 - c / 2)) /
         (b * c);
}

double RampMidpointMean(double a, double b, double c, int k) {
  double sum = 0.0;
  for (int y = 0; y < k; ++y) {
    const double v = (y + 0.5) / k - 0.5;
    for (int x = 0; x < k; ++x) sum += std::max(a + b * ((x + 0.5) / k - 0.5) + c * v, 0.0);
  }
  return sum / (double(k) * k);
}

// How many sub-samples an area pixel needs at a material (AddPixelFootprints).
//
// The mean M_k of a k x k midpoint grid differs from the pixel's mean by
// about c / k^2. Where the shading f is smooth, c = -(f_xx + f_yy) / 24 at
// the centre in pixel units (the midpoint rule's leading term; odd orders
// cancel by symmetry). The centre value is M_1, so the base grid b measures
// it: M_b - M_1 = c (1/b^2 - 1), and M_k is within the tolerance of the value
// for k >= sqrt(|c| / (tolerance value)). Values are summed over the channels
// under a unit light.
class FootprintRule {
 public:
  FootprintRule(const Observation& observation,
                const Material& material,
                const PixelSelection& selection,
                bool light_is_fixed)
      : light_is_fixed_(light_is_fixed),
        circle_(observation.sphere),
        l_(NormalizedDirection(observation.light, "light")),
        material_(material),
        selection_(selection),
        kd_(material.kd.sum()),
        ambient_(material.ambient.sum()),
        p_(material.ToVector()),
        shade_sum_(
            VisitModel(material.model, [](auto model) { return &ShadeSum<decltype(model)>; })) {
    // The half vector as ComputeShadingCosines forms it, once for all normals.
    const Eigen::Vector3d l_plus_v = l_ + kViewDirection;
    const double norm2 = l_plus_v.squaredNorm();
    half_defined_ = !(norm2 < kMinHalfVectorNorm2);
    if (half_defined_) {
      half_ = l_plus_v / std::sqrt(norm2);
      v_dot_h_ = kViewDirection.dot(half_);
    }
    // The specular term's peak (at n = h), which bounds its curvature.
    const Eigen::Vector3d h = half_defined_ ? half_ : l_plus_v.normalized();
    specular_peak_ = (Shade(h) - material.ambient - material.kd * std::max(h.dot(l_), 0.0)).sum();
    // Beckmann's D rises with the angle while tan^2 < 2 m^2 - 1 (SpecularCeiling).
    peak_angle_ = std::atan(std::sqrt(std::max(0.0, 2.0 * material.m * material.m - 1.0)));
    // F(c) for c >= c_i, from the top down: at the pixel the Fresnel cosine is
    // at least some c, and the suffix maximum bounds F over [c, 1].
    for (int i = kFresnelSteps; i >= 0; --i) {
      const double f = FresnelDielectric(double(i) / kFresnelSteps, material.eta);
      fresnel_above_[size_t(i)] =
          i == kFresnelSteps ? f : std::max(f, fresnel_above_[size_t(i) + 1]);
    }
  }

  // 0 where pixel i's centre stands for its mean; else k, with its k x k
  // sub-sample normals in `normals`.
  int SamplesPerSide(const PixelSamples& s, size_t i, std::vector<Eigen::Vector3d>* normals) const {
    const double r = circle_.radius_px, m = material_.m, tolerance = selection_.footprint_tolerance;
    const int base = selection_.footprint_samples;
    const double nz = std::max(s.nz[i], 0.05);
    // The angle a pixel spans on the sphere, about 1/(r n_z) radially.
    const double span = 1.0 / (r * nz);
    // The gradient of n.l across the image, per pixel (n_x = (x - cx)/r,
    // n_y = -(y - cy)/r); the terminator, where max(n.l, 0) has a kink,
    // crosses the pixel if n.l at its centre is within half a diagonal of 0.
    const double n_dot_l_dx = (l_.x() - l_.z() * s.nx[i] / nz) / r;
    const double n_dot_l_dy = (l_.z() * s.ny[i] / nz - l_.y()) / r;
    const double n_dot_l_slope = std::hypot(n_dot_l_dx, n_dot_l_dy);
    const bool on_terminator = std::abs(s.n_dot_l[i]) < M_SQRT1_2 * n_dot_l_slope;
    // Cheap bounds on |c|: the diffuse term curves through n_z only, and
    // |lap n_z| = span^2 (1/n_z + n_z); the lobe, about exp(-(angle/m)^2) at
    // an angle changing by at most `span` per pixel, has |lap| at most
    // 4 (span/m)^2 of its peak. A pixel they put well within the tolerance
    // keeps its centre sample without the test below.
    const double lobe = span / m;
    const bool near_highlight = std::acos(std::clamp(s.n_dot_h[i], -1.0, 1.0)) < 6 * m + 4 * span;
    const double specular_bound = near_highlight ? specular_peak_ * lobe * lobe / 6.0 : 0.0;
    const double diffuse_bound = kd_ * std::abs(l_.z()) * span * span * (1.0 / nz + nz) / 24.0;
    const double value_floor = std::max(ambient_ + kd_ * std::max(s.n_dot_l[i], 0.0), 1e-3);
    // The specular term moves a mean by at most its largest value in the
    // pixel: far from the highlight that ceiling is below the curvature bound.
    double specular_change = specular_bound;
    if (diffuse_bound + specular_change > 0.5 * tolerance * value_floor || on_terminator) {
      specular_change = std::min(specular_change, SpecularCeiling(s, i, n_dot_l_slope));
    }
    if (!on_terminator && diffuse_bound + specular_change <= 0.5 * tolerance * value_floor)
      return 0;
    // The test: the base grid's mean against the centre.
    if (!SubSampleNormals(circle_, s.col[i], s.row[i], base, normals)) return 0;
    const double at_centre = ShadeSum(Eigen::Vector3d(s.nx[i], s.ny[i], s.nz[i]));
    double mean = 0.0;
    for (const Eigen::Vector3d& n : *normals) mean += ShadeSum(n);
    mean /= double(normals->size());
    const double value = std::max(std::abs(mean), 1e-3);
    if (!on_terminator && std::abs(mean - at_centre) <= tolerance * value) return 0;
    const double b2 = double(base) * base;
    double c = std::abs(mean - at_centre) * b2 / (b2 - 1.0);
    // The terminator's kink, a jump of kd |grad n.l| in the slope, costs a
    // midpoint grid at most kd |grad n.l| / (8 k^2), which the test may miss.
    if (on_terminator) c = std::max(c, kd_ * n_dot_l_slope / 8.0);
    // Where the curvature changes sign inside the pixel c is small and the
    // next term is not: for the lobe it is about 0.0125 (span / (m k))^4 of
    // its peak (f'''' / 1920 per axis), within the tolerance for
    // k >= (0.0125 / tolerance)^(1/4) span / m.
    const double lobe_k = near_highlight ? std::pow(0.0125 / tolerance, 0.25) * lobe : 0.0;
    const double most = std::max(base, selection_.footprint_max_samples);
    const double needed = std::max(std::sqrt(c / (tolerance * value)), lobe_k);
    int k = int(std::clamp(std::ceil(needed), double(base), most));
    if (on_terminator && light_is_fixed_) {
      const TerminatorPixel p{s.n_dot_l[i],
                              n_dot_l_dx,
                              n_dot_l_dy,
                              diffuse_bound,
                              specular_bound,
                              specular_change,
                              lobe_k};
      k = FewestAtTheTerminator(p, tolerance * value, k);
    }
    // The finer grid lies in the same square; should a point of it leave the
    // circle (a pixel the selection did not require inside), keep the base grid.
    if (k == base || SubSampleNormals(circle_, s.col[i], s.row[i], k, normals)) return k;
    SubSampleNormals(circle_, s.col[i], s.row[i], base, normals);
    return base;
  }

 private:
  static constexpr int kFresnelSteps = 256;

  // A terminator pixel: n.l at its centre and its gradient per pixel; the
  // smooth terms' curvature bounds (errors c / k^2), the specular ceiling
  // (an error whatever k) and the lobe's least k.
  struct TerminatorPixel {
    double n_dot_l, n_dot_l_dx, n_dot_l_dy;
    double diffuse, specular, specular_ceiling, lobe_k;
  };

  // Under a given light the kink's place in the pixel is known: there the
  // grid's error of the diffuse term, kd |M_k - mean| of max(n.l, 0) with
  // n.l linear across the pixel, is computed instead of bounded, and the
  // smallest k whose error and the smooth terms' bounds (with the curvature
  // of n.l, second order) are within `allowed` is taken; none within it
  // keeps the bound's k, `most`. A fitted light moves the kink, so there the
  // bound. A grid's mean and the pixel's of the specular term differ by at
  // most its ceiling, whatever k.
  int FewestAtTheTerminator(const TerminatorPixel& p, double allowed, int most) const {
    const double exact = RampMeanOverSquare(p.n_dot_l, p.n_dot_l_dx, p.n_dot_l_dy);
    const int base = selection_.footprint_samples;
    for (int k = std::max(base, int(std::ceil(p.lobe_k))); k < most; ++k) {
      const double kink =
          kd_ * std::abs(RampMidpointMean(p.n_dot_l, p.n_dot_l_dx, p.n_dot_l_dy, k) - exact);
      const double k2 = double(k) * k;
      if (kink + p.diffuse / k2 + std::min(p.specular / k2, p.specular_ceiling) <= allowed)
        return k;
    }
    return most;
  }

  // An upper bound on the specular term (channels summed) anywhere in pixel
  // i's square; infinity where the model is not the one-lobe Cook-Torrance
  // bounded here. S = F D G / (n.v) <= F D 2 (n.h) / (v.h), since G <= the
  // shadowing term 2 (n.h)(n.v) / (v.h) (geometry_term.h), so S <= sup F
  // sup D 2 / (v.h) over the square. The normal turns by at most 1/(r n_z)
  // per pixel (|dn/dx|^2 = (n_z^2 + n_x^2) / (r n_z)^2), so within the half
  // diagonal its angle to h is at least the centre's less 0.71 / (r n_z,min),
  // n_z,min at the square's far corner. D = exp(-t / m^2) (1 + t)^2 / m^2
  // with t = tan^2, whose derivative in t has the sign of 2 m^2 - (1 + t):
  // over angles above a, D is largest at max(a, the peak angle). F(n.l)
  // takes the table's suffix maximum above the square's least n.l (n.l is
  // linear across it up to n_z's curvature, which the slope's full length,
  // not its half diagonal's, covers); F(v.h) is one value.
  double SpecularCeiling(const PixelSamples& s, size_t i, double n_dot_l_slope) const {
    constexpr double kInfinity = std::numeric_limits<double>::infinity();
    if (material_.model != ModelKind::kCookTorrance || !half_defined_ || !(v_dot_h_ > 0))
      return kInfinity;
    const double r = circle_.radius_px;
    const double rho = std::sqrt(s.nx[i] * s.nx[i] + s.ny[i] * s.ny[i]) + M_SQRT1_2 / r;
    if (!(rho < 1.0)) return kInfinity;
    const double turn = M_SQRT1_2 / (r * std::sqrt(1.0 - rho * rho));
    const Eigen::Vector3d n(s.nx[i], s.ny[i], s.nz[i]);
    const double angle = std::acos(std::clamp(n.dot(half_), -1.0, 1.0)) - turn;
    if (angle >= M_PI_2) return 0.0;  // n.h <= 0 throughout: S = 0
    const double d = BeckmannD(std::cos(std::max(angle, peak_angle_)), material_.m);
    double f = FresnelDielectric(v_dot_h_, material_.eta);
    if (material_.fresnel_angle == FresnelAngle::kIncidence) {
      const double least = std::clamp(n.dot(l_) - n_dot_l_slope, 0.0, 1.0);
      f = fresnel_above_[size_t(std::floor(least * kFresnelSteps))];
    }
    return material_.ks.sum() * f * d * 2.0 / v_dot_h_;
  }

  Eigen::Vector3d Shade(const Eigen::Vector3d& n) const {
    return ShadeMaterial(material_, n, l_, Eigen::Vector3d::Ones());
  }
  // Shade(n).sum(), the same sums without ShadeMaterial's per-call set-up
  // (the material's vector, the model's dispatch, the half vector): the test
  // below runs it 17 times per tested pixel.
  double ShadeSum(const Eigen::Vector3d& n) const {
    return shade_sum_(Cosines(n), p_.data(), material_.fresnel_angle);
  }
  // ComputeShadingCosines(n, l, v), its half vector taken from the constructor.
  ShadingCosines<double> Cosines(const Eigen::Vector3d& n) const {
    if (!half_defined_) return ComputeShadingCosines<double>(n, l_, kViewDirection);
    return {n.dot(l_), n.dot(kViewDirection), n.dot(half_), v_dot_h_};
  }
  template <typename Model>
  static double ShadeSum(const ShadingCosines<double>& c, const double* p, FresnelAngle angle) {
    const std::array<double, Model::kNumBasis> basis = Model::Basis(c, p, angle);
    double sum = ModelChannel<Model>(basis, p, 0, true);
    for (int ch = 1; ch < 3; ++ch) sum += ModelChannel<Model>(basis, p, ch, true);
    return sum;
  }

  bool light_is_fixed_;
  Circle circle_;
  Eigen::Vector3d l_;
  const Material& material_;
  const PixelSelection& selection_;
  double kd_, ambient_, specular_peak_ = 0.0;
  Eigen::Vector3d half_ = Eigen::Vector3d::Zero();
  bool half_defined_ = false;
  double v_dot_h_ = 0.0, peak_angle_ = 0.0;
  std::array<double, kFresnelSteps + 1> fresnel_above_{};
  MaterialVector p_;
  double (*shade_sum_)(const ShadingCosines<double>&, const double*, FresnelAngle);
};

}  // namespace

constexpr EnumName<PixelFootprint> kFootprints[] = {{PixelFootprint::kArea, "area"},
                                                    {PixelFootprint::kPoint, "point"}};

const char* PixelFootprintName(PixelFootprint footprint) { return NameOf(footprint, kFootprints); }

PixelFootprint ParsePixelFootprint(const std::string& name) {
  if (const std::optional<PixelFootprint> f = ValueOf(name, kFootprints)) return *f;
  throw std::invalid_argument("pixel footprint '" + name + "' is not 'area' or 'point'");
}

size_t AddPixelFootprints(const Observation& observation,
                          const Material& material,
                          const PixelSelection& selection,
                          PixelSamples* s,
                          bool light_is_fixed) {
  s->footprint_begin.assign(s->size() + 1, 0);
  s->sub_n_dot_l.clear();
  s->sub_n_dot_h.clear();
  s->sub_nx.clear();
  s->sub_ny.clear();
  s->sub_nz.clear();
  // Point pixels: the centre sample is the pixel's value, nothing to integrate.
  if (selection.footprint == PixelFootprint::kPoint || selection.footprint_samples <= 1) {
    s->footprint_begin.clear();
    return 0;
  }
  const FootprintRule rule(observation, material, selection, light_is_fixed);
  const Eigen::Vector3d l = NormalizedDirection(observation.light, "light");
  const Eigen::Vector3d h = (l + kViewDirection).normalized();
  size_t integrated = 0;
  std::vector<Eigen::Vector3d> normals;
  for (size_t i = 0; i < s->size(); ++i) {
    s->footprint_begin[i] = uint32_t(s->sub_nz.size());
    if (s->Weight(i) != 1.0)
      continue;  // an aggregated block (block_aggregation.h): smooth by construction
    if (rule.SamplesPerSide(*s, i, &normals) == 0) continue;
    for (const Eigen::Vector3d& n : normals) {
      s->sub_n_dot_l.push_back(n.dot(l));
      s->sub_n_dot_h.push_back(n.dot(h));
      s->sub_nx.push_back(n.x());
      s->sub_ny.push_back(n.y());
      s->sub_nz.push_back(n.z());
    }
    ++integrated;
  }
  s->footprint_begin[s->size()] = uint32_t(s->sub_nz.size());
  return integrated;
}

size_t AggregateSmoothPixels(const Observation& observation,
                             const Material& material,
                             int k,
                             double selection_tolerance,
                             PixelSamples* s) {
  if (k <= 1 || s->size() == 0) return 0;
  const Eigen::Vector3d l = NormalizedDirection(observation.light, "light");
  const Eigen::Vector3d h = (l + kViewDirection).normalized();
  // Index of each selected pixel in its bounding box; -1 where not selected.
  int col0 = s->col[0], col1 = s->col[0], row0 = s->row[0], row1 = s->row[0];
  for (size_t i = 0; i < s->size(); ++i) {
    col0 = std::min(col0, s->col[i]);
    col1 = std::max(col1, s->col[i]);
    row0 = std::min(row0, s->row[i]);
    row1 = std::max(row1, s->row[i]);
  }
  const int w = col1 - col0 + 1, hgt = row1 - row0 + 1;
  std::vector<int32_t> index;
  AssignOnHugePages(&index, size_t(w) * hgt, int32_t(-1));
  for (size_t i = 0; i < s->size(); ++i)
    index[size_t(s->row[i] - row0) * w + (s->col[i] - col0)] = int32_t(i);
  std::vector<uint8_t> taken(s->size(), 0);
  PixelSamples out;
  out.observation = s->observation;
  out.v_dot_h = s->v_dot_h;
  size_t aggregated = 0;
  const fit_internal::BlockRule rule(material, l, h, selection_tolerance);
  std::vector<int32_t> members(size_t(k) * k);
  std::vector<fit_internal::BlockMember> block;
  for (int by = row0 - (row0 % k); by <= row1; by += k) {
    for (int bx = col0 - (col0 % k); bx <= col1; bx += k) {
      bool whole = true;
      for (int dy = 0; dy < k && whole; ++dy) {
        for (int dx = 0; dx < k && whole; ++dx) {
          const int col = bx + dx, row = by + dy;
          const int32_t i = col < col0 || col > col1 || row < row0 || row > row1
                                ? -1
                                : index[size_t(row - row0) * w + (col - col0)];
          members[size_t(dy) * k + dx] = i;
          whole = i >= 0 && !s->censored[size_t(i)];
        }
      }
      if (!whole) continue;
      block.clear();
      for (int32_t i : members) {
        fit_internal::BlockMember b{
            Eigen::Vector3d(s->nx[i], s->ny[i], s->nz[i]), s->n_dot_l[i], {}};
        for (int c = 0; c < 3; ++c) b.value[c] = s->value[3 * i + c];
        block.push_back(b);
      }
      if (!rule.Aggregate(block, bx, by, &out)) continue;
      for (int32_t i : members) taken[size_t(i)] = 1;
      ++aggregated;
    }
  }
  for (size_t i = 0; i < s->size(); ++i) {
    if (taken[i]) continue;
    fit_internal::PushSample(&out,
                             s->col[i],
                             s->row[i],
                             Eigen::Vector3d(s->nx[i], s->ny[i], s->nz[i]),
                             s->n_dot_l[i],
                             h,
                             &s->value[3 * i],
                             s->censored[i]);
    out.weight.push_back(1.0f);
    out.mean_normal_length.push_back(1.0f);
  }
  *s = std::move(out);
  return aggregated;
}

std::vector<PixelSamples> Subsample(const std::vector<PixelSamples>& samples,
                                    size_t target,
                                    std::vector<std::vector<uint32_t>>* kept) {
  size_t total = 0;
  for (const auto& s : samples) total += s.size();
  if (kept) {
    kept->assign(samples.size(), {});
    if (total <= target || total == 0) {
      for (size_t k = 0; k < samples.size(); ++k)
        for (size_t i = 0; i < samples[k].size(); ++i) (*kept)[k].push_back(uint32_t(i));
    }
  }
  if (total <= target || total == 0) return samples;
  const size_t stride = (total + target - 1) / target;
  auto brightness = [](const PixelSamples& s, size_t i) {
    return s.value[3 * i] + s.value[3 * i + 1] + s.value[3 * i + 2];
  };
  // The 99th percentile of brightness, from every k-th pixel (plenty for a
  // percentile; sorting all of a 24 MP photo's pixels is not).
  std::vector<double> sorted;
  sorted.reserve(2 * target + 16);
  const size_t sample_stride = std::max<size_t>(1, total / (2 * target));
  size_t k = 0;
  for (const auto& s : samples)
    for (size_t i = 0; i < s.size(); ++i, ++k)
      if (k % sample_stride == 0) sorted.push_back(brightness(s, i));
  // The brightest percent, but never more than half the target (a 24 MP
  // photo's brightest percent is 68k pixels).
  const double fraction = std::max(0.99, 1.0 - 0.5 * double(target) / double(total));
  const size_t q = size_t(fraction * double(sorted.size() - 1));
  std::nth_element(sorted.begin(), sorted.begin() + q, sorted.end());
  const double bright = sorted[q];

  std::vector<PixelSamples> out;
  k = 0;
  for (const auto& s : samples) {
    PixelSamples sub;
    sub.observation = s.observation;
    sub.v_dot_h = s.v_dot_h;
    for (size_t i = 0; i < s.size(); ++i, ++k) {
      if (k % stride != 0 && brightness(s, i) < bright) continue;
      if (kept) (*kept)[out.size()].push_back(uint32_t(i));
      sub.col.push_back(s.col[i]);
      sub.row.push_back(s.row[i]);
      sub.nx.push_back(s.nx[i]);
      sub.ny.push_back(s.ny[i]);
      sub.nz.push_back(s.nz[i]);
      sub.n_dot_l.push_back(s.n_dot_l[i]);
      sub.n_dot_h.push_back(s.n_dot_h[i]);
      for (int c = 0; c < 3; ++c) sub.value.push_back(s.value[3 * i + c]);
      sub.censored.push_back(s.censored[i]);
      if (!s.weight.empty()) sub.weight.push_back(s.weight[i]);
      if (!s.mean_normal_length.empty()) sub.mean_normal_length.push_back(s.mean_normal_length[i]);
    }
    out.push_back(std::move(sub));
  }
  return out;
}

}  // namespace ctfit
