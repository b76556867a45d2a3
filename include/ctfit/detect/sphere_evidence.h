#pragma once
// Is a circle a sphere? The shading test: a sphere's interior is brightness
// on the normals its circle implies (geometry/sphere.h), a flat disc's
// (a coin, a plate, an LED, a printed dot) is brightness in image
// coordinates.
//
// Model. Luminance L over the disc (see kEvidenceMaxRho) is fitted three
// times by weighted least squares, with the same robust weights:
//   planar:    L = a . (1, n_x, n_y)                      a tilted flat disc
//   quadratic: L = planar + c . (n_x^2, n_x n_y, n_y^2)   a shaded flat disc
//   sphere:    L = quadratic + b . (n_z, n_z n_x, n_z n_y)
// (n_x, n_y are image coordinates over the radius.) The sphere model spans
// exactly the spherical harmonics of order <= 2 in n, which hold about 99% of
// any Lambertian shading under distant light (R. Ramamoorthi and P.
// Hanrahan, "An efficient representation for irradiance environment maps",
// SIGGRAPH 2001). Highlights, texture and reflections are outliers: Huber
// weights from the sphere fit (scale from the residuals' MAD, at least the
// pixel noise) keep them from deciding.
//
// Confidence = explained * max(beyond_quadratic, within_noise) * gate, where
//   explained        = 1 - V_sphere / V_planar: the share of what a flat disc
//                      leaves unexplained that shading on the normals explains;
//   beyond_quadratic = 1 - V_sphere / V_quadratic: the same against a flat
//                      disc with smooth (vignetted, dished) paint, which only
//                      n_z's rim fall-off tells apart;
//   within_noise     = 1 / (1 + V_sphere / (kEvidenceNoiseFactor noise^2)):
//                      near 1 where the sphere explains the disc down to the
//                      noise (a frontally lit sphere, whose shading a
//                      quadratic nearly matches);
//   gate             = snr^2 / (snr^2 + kEvidenceSnrHalf^2), snr =
//                      sqrt(V_planar - V_sphere) / noise (a uniform disc has
//                      nothing to explain).
// 1: the interior is shading on a sphere; 0: a flat disc, texture or noise.
// Textured and dished discs (coins, craters, cells, faces) score below 0.3.
//
// A mirror (chrome) ball has no shading: it shows its surroundings, dark in
// a capture, and the light as one compact highlight (highlight.h). Its
// evidence is 1 - 10 p95 / peak: how far that highlight outshines the rest of
// the disc (95th percentile of the sampled luminance; nothing unless it is
// below a tenth of the peak, 0.5 at a twentieth). This route also
// accepts a dark disc with a bright compact spot (a pupil with a catchlight),
// so it is the weaker test; the confidence is the larger of the two.

#include "ctfit/geometry/sphere.h"
#include "ctfit/image/image.h"

namespace ctfit {

// The disc sampled: rho <= kEvidenceMaxRho and at least kEvidenceRimMarginPx
// inside the circle (the rim's pixels mix sphere and background, and a
// circle is known to a pixel or so).
inline constexpr double kEvidenceMaxRho = 0.985;
inline constexpr double kEvidenceRimMarginPx = 1.5;
// The shading's RMS, in noise sigmas, at which its evidence counts half, and
// the residual variance, in noise variances, at which within_noise is 0.5.
inline constexpr double kEvidenceNoiseFactor = 30.0;
inline constexpr double kEvidenceSnrHalf = 1.5;
// A mirror ball's highlight: at least this many pixels (not a hot pixel or a
// glint on a coin's edge) and at most this share of the disc.
inline constexpr int kMirrorMinPixels = 4;
inline constexpr double kMirrorMaxShare = 0.02;

struct ShadingEvidence {
  double confidence = 0.0;        // in [0, 1]: the larger of the shading's and `mirror`
  double explained = 0.0;         // 1 - V_sphere / V_planar, in [0, 1]
  double beyond_quadratic = 0.0;  // 1 - V_sphere / V_quadratic, in [0, 1]
  double within_noise = 0.0;      // in (0, 1]
  double snr = 0.0;               // sqrt(V_planar - V_sphere) / noise
  double noise = 0.0;             // pixel noise sigma, linear luminance
  int samples = 0;                // pixels used
  double mirror = 0.0;            // a mirror ball's evidence, in [0, 1] (see below)
};

// The shading test of `circle` in `image` (linear values). Samples at most
// about 5000 pixels on a grid, so its cost does not grow with the radius.
// A circle with fewer than 30 pixels inside the image gets confidence 0.
ShadingEvidence SphereShadingEvidence(const Image& image, const Circle& circle);

}  // namespace ctfit
