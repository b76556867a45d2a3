#pragma once
// The fit report's header text (fit_report.h): the fit's outcome, each
// parameter's verdict with its value and sigma, and every warning, wrapped by
// measured width (report_drawing.h) so that no line runs off the page.

#include <string>
#include <vector>

#include "ctfit/fit/fit_material.h"

namespace ctfit::report_internal {

constexpr double kHeaderScale = 0.5;  // font scale of the header's lines

// The lines, `note` after the outcome, each at most `width` px at kHeaderScale.
std::vector<std::string> HeaderLines(const FitResult& result, const std::string& note, int width);

}  // namespace ctfit::report_internal
