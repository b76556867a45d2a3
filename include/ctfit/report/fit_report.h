#pragma once
// A picture of a fit for a person to judge it by: a header with the fit's
// outcome, each parameter's verdict (fitted, fixed, prior, ...) with its value
// and sigma, the warnings and a legend; then one row per image with the
// input, the fitted render at the same exposure, the signed residual as the
// fit computes it (pixel areas, censoring) with its color scale, the pixels
// the fit used (from its own record, FitResult::pixel_use: used, lower
// bounds, and why the others were left out), measured against fitted
// luminance along the row through the highlight, and a polar plot of its
// light (fitted against given with --fit-light). OpenCV draws it (privately).

#include <string>
#include <vector>

#include "ctfit/fit/fit_material.h"
#include "ctfit/fit/observation.h"

namespace ctfit {

// Every image, `rows_per_page` to a picture: `path` (report.png) holds the
// first, report.2.png the next, and so on; each page's header says which
// images it shows. `observations` are those of the fit, with the lights it
// used (ObservationsWithLights). Writes each page atomically; returns the
// paths written. Throws std::invalid_argument for rows_per_page < 1 and
// std::runtime_error if a page cannot be written.
std::vector<std::string> WriteFitReportPages(const std::string& path,
                                             const std::vector<Observation>& observations,
                                             const FitResult& result,
                                             int rows_per_page = 8);

// The header's text lines: the outcome, the verdicts and the warnings, as
// each page draws them (wrapped to its width).
std::vector<std::string> FitReportHeader(const FitResult& result);

// The path of page `page` (1-based) of a report at `path`.
std::string ReportPagePath(const std::string& path, int page);

}  // namespace ctfit
