// Pixel footprints (PixelSelection::footprint): an area pixel is predicted as
// its square's mean, with as many sub-samples as the shading's curvature
// across it needs; a point pixel by its centre. Held against the independent
// peer renderer (../shared/peers/render_sphere.py): supersampled renders
// (--ss 8) measure area, centre-sampled ones (--ss 1) measure points.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <utility>

#include "../support/run_command.h"
#include "../support/test_scenes.h"
#include "ctfit/fit/fit_material.h"
#include "ctfit/util/parse.h"

namespace ctfit {
namespace {

bool PeerAvailable(std::string* why) {
  if (!std::filesystem::exists("/usr/bin/python3")) {
    *why = "/usr/bin/python3 is not installed (scripts/setup installs it)";
    return false;
  }
  if (!std::filesystem::exists(std::string(CTFIT_SHARED_PEERS) + "/render_sphere.py")) {
    *why = std::string("the peer renderer is absent (") + CTFIT_SHARED_PEERS + ")";
    return false;
  }
  if (testing::RunShell("/usr/bin/python3 -c 'import numpy, OpenImageIO'").code != 0) {
    *why = "python3's numpy or OpenImageIO is not installed (scripts/setup installs them)";
    return false;
  }
  return true;
}

// A sharp highlight on a sphere of radius > 100 px, off the pixel grid.
struct PeerCase {
  double m;
  const char* light;
  Circle circle;
};

const PeerCase kCases[] = {
    {0.05, "-0.5,0.2,1", {128.3, 127.6, 104.7}},
    {0.08, "0.3,0.4,1", {127.8, 128.35, 108.2}},
    {0.2, "-0.5,0.2,1", {128.45, 127.9, 101.3}},
};

Material TruthFor(const PeerCase& c) {
  return testing::MakeMaterial(c.m, 1.5, 0.4, {0.5, 0.3, 0.2}, {0.02, 0.015, 0.01});
}

// ctfit's own render of `c` at 256 px, one sample per pixel centre, with the
// case's circle and light.
Observation CentreSampledRender(const PeerCase& c) {
  RenderOptions o = testing::CentreSampledScene(ParseVector3(c.light, "light"), 256);
  o.circle = c.circle;
  return testing::RenderObservation(TruthFor(c), o);
}

// The peer's noiseless float EXR of `c` with ss x ss samples per pixel (1:
// the pixel centre), as an observation with the true circle and light.
// Rendered once per process.
const Observation& PeerRender(const PeerCase& c, int ss) {
  static std::map<std::pair<double, int>, Observation> renders;
  const auto key = std::make_pair(c.m, ss);
  if (auto it = renders.find(key); it != renders.end()) return it->second;
  char name[64];
  std::snprintf(name, sizeof(name), "footprint_m%.2f_ss%d.exr", c.m, ss);
  const std::string path = testing::TempPath(name);
  const Material t = TruthFor(c);
  char args[512];
  std::snprintf(args,
                sizeof(args),
                " --size 256 --circle %.17g,%.17g,%.17g --ss %d --m %.17g --eta %.17g --ks %.17g"
                " --kd=%.17g,%.17g,%.17g --ambient=%.17g,%.17g,%.17g --light=%s --fresnel nl",
                c.circle.cx_px,
                c.circle.cy_px,
                c.circle.radius_px,
                ss,
                t.m,
                t.eta,
                t.ks.x(),
                t.kd.x(),
                t.kd.y(),
                t.kd.z(),
                t.ambient.x(),
                t.ambient.y(),
                t.ambient.z(),
                c.light);
  const std::string command =
      std::string("/usr/bin/python3 ") + CTFIT_SHARED_PEERS + "/render_sphere.py " + path + args;
  const testing::CommandResult run = testing::RunShell(command);
  if (run.code != 0) throw std::runtime_error(command + ": " + run.output);
  Observation obs;
  obs.image = std::make_shared<Image>(ReadImage(path));
  obs.sphere = c.circle;
  obs.light = ParseVector3(c.light, "light");
  obs.label = path;
  return renders.emplace(key, std::move(obs)).first->second;
}

// Relative errors of m, eta, ks and kd (its worst channel), absolute of
// ambient (its worst channel).
struct Errors {
  double m, eta, ks, kd, ambient;
  double WorstRelative() const { return std::max({m, eta, ks, kd}); }
};

Errors FitPeer(const PeerCase& c, int ss, PixelFootprint footprint) {
  FitOptions options;
  options.selection.footprint = footprint;
  options.light_sigma_deg = 0.0;  // the peer renders with exactly this light: eta is fitted
  const FitResult r = FitMaterial({PeerRender(c, ss)}, options);
  EXPECT_TRUE(r.usable);
  const Material truth = TruthFor(c);
  Errors e;
  e.m = std::abs(r.material.m / truth.m - 1);
  e.eta = std::abs(r.material.eta / truth.eta - 1);
  e.ks = std::abs(r.material.ks.x() / truth.ks.x() - 1);
  e.kd = (r.material.kd.array() / truth.kd.array() - 1).abs().maxCoeff();
  e.ambient = (r.material.ambient - truth.ambient).cwiseAbs().maxCoeff();
  std::printf(
      "m %.2f, --ss %d, %s footprint: relative errors m %.1e eta %.1e ks %.1e kd %.1e, ambient "
      "%.1e "
      "(absolute); %zu pixels integrated\n",
      c.m,
      ss,
      PixelFootprintName(footprint),
      e.m,
      e.eta,
      e.ks,
      e.kd,
      e.ambient,
      r.footprint_pixels);
  return e;
}

TEST(PixelFootprint, NamesParseBackAndAnUnknownNameIsRefusedByName) {
  for (PixelFootprint f : {PixelFootprint::kArea, PixelFootprint::kPoint}) {
    EXPECT_EQ(ParsePixelFootprint(PixelFootprintName(f)), f);
  }
  EXPECT_STREQ(PixelFootprintName(PixelFootprint::kArea), "area");
  EXPECT_STREQ(PixelFootprintName(PixelFootprint::kPoint), "point");
  try {
    ParsePixelFootprint("pixel");
    FAIL() << "accepted 'pixel'";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'pixel'"), std::string::npos) << e.what();
  }
}

// The material's RGB under a unit light at the normal of image point (x, y).
Eigen::Vector3d ShadeAt(
    const Material& material, const Circle& circle, const Eigen::Vector3d& l, double x, double y) {
  return ShadeMaterial(material, *SphereNormalAt(circle, x, y), l, Eigen::Vector3d::Ones());
}

// Against the mean of a 61 x 61 grid (no multiple of the grids used): away
// from the terminator every pixel's prediction is within a few 1e-5 of its
// brightness, integrated or not; k above 8 is spent only on the highlight,
// the terminator and the outermost rim (where n_z, whose curvature grows as
// 1/n_z^3, is below 0.3); the whole costs fewer sub-samples than 4 x 4 everywhere.
TEST(PixelFootprint, AreaPredictionIsTheSquaresMeanAndLargeKStaysAtTheHighlightTerminatorAndRim) {
  const PeerCase c = kCases[0];  // m 0.05: the sharpest highlight, where k reaches its maximum
  const Material material = TruthFor(c);
  const Observation obs = CentreSampledRender(c);
  const PixelSelection selection;
  PixelSamples s = SelectPixels(obs, 0, selection);
  const size_t integrated = AddPixelFootprints(obs, material, selection, &s);
  const Eigen::Vector3d l = obs.light.normalized();
  const double r = c.circle.radius_px;
  double worst_integrated = 0, worst_centre = 0, worst_terminator = 0;
  int largest_k = 1;
  for (size_t i = 0; i < s.size(); ++i) {
    // The terminator within two pixels' change of n.l (about 1/(r n_z)).
    const bool terminator = std::abs(s.n_dot_l[i]) < 2.0 / (r * s.nz[i]);
    Eigen::Vector3d predicted = ShadeAt(material, c.circle, l, s.col[i] + 0.5, s.row[i] + 0.5);
    int k = 1;
    if (s.HasFootprint(i)) {
      // The prediction as the residuals form it: the mean over the stored sub-samples.
      const uint32_t first = s.footprint_begin[i], last = s.footprint_begin[i + 1];
      predicted.setZero();
      for (uint32_t j = first; j < last; ++j) {
        predicted += ShadeMaterial(
            material, {s.sub_nx[j], s.sub_ny[j], s.sub_nz[j]}, l, Eigen::Vector3d::Ones());
      }
      predicted /= double(last - first);
      k = int(std::lround(std::sqrt(double(last - first))));
      EXPECT_EQ(size_t(k) * k, last - first);
    } else if (i % 4 != 0) {
      continue;  // a quarter of the centre-sampled pixels is plenty
    }
    largest_k = std::max(largest_k, k);
    if (k > 8) {
      const double off_highlight = std::acos(std::min(s.n_dot_h[i], 1.0));
      EXPECT_TRUE(terminator || off_highlight < 3 * c.m || s.nz[i] < 0.3)
          << "k " << k << " at pixel " << s.col[i] << "," << s.row[i] << ", " << off_highlight
          << " rad off the highlight, n_z " << s.nz[i];
    }
    constexpr int kReference = 61;
    Eigen::Vector3d reference = Eigen::Vector3d::Zero();
    for (int y = 0; y < kReference; ++y) {
      for (int x = 0; x < kReference; ++x) {
        reference += ShadeAt(material,
                             c.circle,
                             l,
                             s.col[i] + (x + 0.5) / kReference,
                             s.row[i] + (y + 0.5) / kReference);
      }
    }
    reference /= double(kReference * kReference);
    const double error = std::abs(predicted.sum() - reference.sum()) / reference.sum();
    double& worst = terminator          ? worst_terminator
                    : s.HasFootprint(i) ? worst_integrated
                                        : worst_centre;
    worst = std::max(worst, error);
  }
  std::printf(
      "%zu of %zu pixels integrated with %zu sub-samples (k up to %d); worst error of the "
      "brightness: "
      "integrated %.2e, centre samples %.2e, at the terminator %.2e\n",
      integrated,
      s.size(),
      s.sub_nz.size(),
      largest_k,
      worst_integrated,
      worst_centre,
      worst_terminator);
  EXPECT_EQ(largest_k, selection.footprint_max_samples);
  // The tolerance is 2e-5; the second-order estimate of the error and the
  // maximum k at the highlight's peak leave a little above it.
  EXPECT_LT(worst_integrated, 4e-5);
  EXPECT_LT(worst_centre, 4e-5);
  // The terminator's pixels are dark (ambient plus a sliver of diffuse):
  // there the kink's error at k = 16 is still 1e-4 of their own brightness,
  // about 1e-5 of the lit side's.
  EXPECT_LT(worst_terminator, 3e-4);
  EXPECT_LT(s.sub_nz.size(), 16 * s.size());
}

// The mean of pixel i's brightness (channels summed) over its stored
// sub-samples, and over a 61 x 61 grid (no multiple of the grids used).
double PredictedBrightness(const PixelSamples& s,
                           size_t i,
                           const Material& material,
                           const Eigen::Vector3d& l) {
  const uint32_t first = s.footprint_begin[i], last = s.footprint_begin[i + 1];
  double sum = 0.0;
  for (uint32_t j = first; j < last; ++j)
    sum +=
        ShadeMaterial(material, {s.sub_nx[j], s.sub_ny[j], s.sub_nz[j]}, l, Eigen::Vector3d::Ones())
            .sum();
  return sum / double(last - first);
}

double ReferenceBrightness(const PixelSamples& s,
                           size_t i,
                           const Material& material,
                           const Circle& circle,
                           const Eigen::Vector3d& l) {
  constexpr int kReference = 61;
  double sum = 0.0;
  for (int y = 0; y < kReference; ++y)
    for (int x = 0; x < kReference; ++x)
      sum += ShadeAt(material,
                     circle,
                     l,
                     s.col[i] + (x + 0.5) / kReference,
                     s.row[i] + (y + 0.5) / kReference)
                 .sum();
  return sum / double(kReference * kReference);
}

// Under a given light the terminator's pixels take the fewest sub-samples
// whose computed kink error is within the tolerance: fewer than the bound
// gives (which takes the maximum there), and each such pixel's prediction
// within a few times the tolerance of its mean (the rest of the error is
// the curvature of n.l across the pixel, second order).
TEST(PixelFootprint, UnderAGivenLightTerminatorPixelsTakeFewerSubSamplesWithinTheTolerance) {
  const PeerCase c = kCases[2];
  const Material material = TruthFor(c);
  const Observation obs = CentreSampledRender(c);
  const PixelSelection selection;
  PixelSamples bound = SelectPixels(obs, 0, selection);
  PixelSamples computed = bound;
  AddPixelFootprints(obs, material, selection, &bound, false);
  AddPixelFootprints(obs, material, selection, &computed, true);
  ASSERT_EQ(bound.size(), computed.size());
  const Eigen::Vector3d l = obs.light.normalized();
  size_t bound_subs = 0, computed_subs = 0, fewer = 0, terminator = 0;
  double worst = 0.0;
  for (size_t i = 0; i < bound.size(); ++i) {
    const uint32_t nb = bound.footprint_begin[i + 1] - bound.footprint_begin[i];
    const uint32_t nc = computed.footprint_begin[i + 1] - computed.footprint_begin[i];
    // Only the terminator's pixels change.
    if (nb == nc) continue;
    ++terminator;
    bound_subs += nb;
    computed_subs += nc;
    fewer += nc < nb;
    const double reference = ReferenceBrightness(computed, i, material, c.circle, l);
    const double error = std::abs(PredictedBrightness(computed, i, material, l) - reference);
    worst = std::max(worst, error / reference);
  }
  std::printf("%zu terminator pixels change: %zu sub-samples instead of %zu; worst error %.2e\n",
              terminator,
              computed_subs,
              bound_subs,
              worst);
  EXPECT_GT(terminator, 20u);
  EXPECT_EQ(fewer, terminator);  // k only ever decreases
  EXPECT_LT(double(computed_subs), 0.8 * double(bound_subs));
  EXPECT_LT(worst, 3.0 * selection.footprint_tolerance);
}

// The rule's cheap bounds (the curvature bound, and far from the highlight
// the specular term's ceiling) only ever keep a pixel's centre where the test
// itself would: its base grid's mean within the tolerance of the centre.
// Across roughnesses on both sides of Beckmann's turning point (m = 1/sqrt 2,
// beyond which D rises off the peak), both Fresnel cosines and lights from
// near the view to grazing.
TEST(PixelFootprint, EveryPixelKeptAtItsCentrePassesTheBaseGridTest) {
  const PixelSelection selection;
  const int base = selection.footprint_samples;
  size_t kept = 0, checked_cases = 0;
  for (double m : {0.08, 0.3, 0.55, 0.9}) {
    for (FresnelAngle angle : {FresnelAngle::kIncidence, FresnelAngle::kHalf}) {
      for (const Eigen::Vector3d& light : {Eigen::Vector3d(0.2, -0.1, 1.0),
                                           Eigen::Vector3d(-0.7, 0.4, 0.6),
                                           Eigen::Vector3d(0.9, 0.3, 0.25)}) {
        const Material material = testing::MakeMaterial(m,
                                                        angle == FresnelAngle::kHalf ? 2.2 : 1.4,
                                                        0.8,
                                                        {0.4, 0.3, 0.2},
                                                        {0.01, 0.01, 0.01},
                                                        angle);
        const Observation obs = testing::RenderObservation(
            material, testing::CentreSampledScene(light.normalized(), 200));
        PixelSamples s = SelectPixels(obs, 0, selection);
        AddPixelFootprints(obs, material, selection, &s, true);
        const Eigen::Vector3d l = light.normalized();
        for (size_t i = 0; i < s.size(); ++i) {
          if (s.HasFootprint(i)) continue;
          const double centre =
              ShadeAt(material, obs.sphere, l, s.col[i] + 0.5, s.row[i] + 0.5).sum();
          double mean = 0.0;
          for (int y = 0; y < base; ++y)
            for (int x = 0; x < base; ++x)
              mean += ShadeAt(material,
                              obs.sphere,
                              l,
                              s.col[i] + (x + 0.5) / base,
                              s.row[i] + (y + 0.5) / base)
                          .sum();
          mean /= double(base * base);
          const double value = std::max(std::abs(mean), 1e-3);
          ASSERT_LE(std::abs(mean - centre), selection.footprint_tolerance * value)
              << "m " << m << ", light " << l.transpose() << ": pixel " << s.col[i] << ","
              << s.row[i] << " kept at its centre, n.h " << s.n_dot_h[i] << ", n_z " << s.nz[i];
          ++kept;
        }
        ++checked_cases;
      }
    }
  }
  std::printf("%zu pixels kept at their centre in %zu cases, each within the tolerance\n",
              kept,
              checked_cases);
  EXPECT_GT(kept, 100000u);
}

TEST(PixelFootprint, PointPixelsGetNoSubSamples) {
  const PeerCase c = kCases[0];
  RenderOptions o = testing::CentreSampledScene(ParseVector3(c.light, "light"), 256);
  o.circle = c.circle;
  const Observation obs = testing::RenderObservation(TruthFor(c), o);
  PixelSelection selection;
  PixelSamples s = SelectPixels(obs, 0, selection);
  EXPECT_GT(AddPixelFootprints(obs, TruthFor(c), selection, &s), 1000u);
  selection.footprint = PixelFootprint::kPoint;
  EXPECT_EQ(AddPixelFootprints(obs, TruthFor(c), selection, &s), 0u);
  EXPECT_TRUE(s.footprint_begin.empty());
  EXPECT_TRUE(s.sub_nz.empty());
}

// Each kind of render fitted with the other footprint must miss by more than
// 1e-3 and by several times the right footprint's error: the option matters.
void ExpectWorse(const Errors& wrong, const Errors& right, const PeerCase& c, int ss) {
  EXPECT_GT(wrong.WorstRelative(), std::max(1e-3, 5 * right.WorstRelative()))
      << "m " << c.m << ", --ss " << ss;
}

// Tolerances: m 2e-4, eta 1e-3, ks 1e-3, kd 1e-4 relative; ambient 1e-4
// absolute. ks at m 0.05 has 2.5e-3: there the reference itself is off a
// pixel's mean, its 8 x 8 grid by about c / 64 (c, the midpoint rule's
// constant, about (span/m)^2 / 6 of the peak: 1e-4 at the peak), which the
// fit, ks and eta trading almost one for one, reads as ks 1.6e-3 (the finer
// render of AreaFitsAFinerPeerRenderOfTheSharpestHighlightWithinATenthOfAPercent
// shows it).
TEST(PixelFootprint, AreaFitsSupersampledPeerRendersAndPointMissesThem) {
  std::string why;
  if (!PeerAvailable(&why)) GTEST_SKIP() << why;
  for (const PeerCase& c : kCases) {
    const Errors e = FitPeer(c, 8, PixelFootprint::kArea);
    EXPECT_LT(e.m, 2e-4) << "m " << c.m;
    EXPECT_LT(e.eta, 1e-3) << "m " << c.m;
    EXPECT_LT(e.ks, c.m < 0.06 ? 2.5e-3 : 1e-3) << "m " << c.m;
    EXPECT_LT(e.kd, 1e-4) << "m " << c.m;
    EXPECT_LT(e.ambient, 1e-4) << "m " << c.m;
    ExpectWorse(FitPeer(c, 8, PixelFootprint::kPoint), e, c, 8);
  }
}

// The sharpest case rendered with 20 x 20 samples per pixel, whose mean is
// six times closer to the square's than 8 x 8's (the error falls as 1/ss^2).
TEST(PixelFootprint, AreaFitsAFinerPeerRenderOfTheSharpestHighlightWithinATenthOfAPercent) {
  std::string why;
  if (!PeerAvailable(&why)) GTEST_SKIP() << why;
  const Errors e = FitPeer(kCases[0], 20, PixelFootprint::kArea);
  EXPECT_LT(e.m, 2e-4);
  EXPECT_LT(e.eta, 1e-3);
  EXPECT_LT(e.ks, 1e-3);
  EXPECT_LT(e.kd, 1e-4);
  EXPECT_LT(e.ambient, 1e-4);
}

// Centre samples predicted by centre samples: the same model, so only the
// optimiser's and float32's precision remain (m, eta, ks, kd 1e-4 relative,
// ambient 1e-4 absolute).
TEST(PixelFootprint, PointFitsCentreSampledPeerRendersAndAreaMissesThem) {
  std::string why;
  if (!PeerAvailable(&why)) GTEST_SKIP() << why;
  for (const PeerCase& c : kCases) {
    const Errors e = FitPeer(c, 1, PixelFootprint::kPoint);
    EXPECT_LT(e.WorstRelative(), 1e-4) << "m " << c.m;
    EXPECT_LT(e.ambient, 1e-4) << "m " << c.m;
    ExpectWorse(FitPeer(c, 1, PixelFootprint::kArea), e, c, 1);
  }
}

}  // namespace
}  // namespace ctfit
