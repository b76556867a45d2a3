#pragma once
// A picture of a fit for a person to judge it by: one row per image with the
// input, the fitted render at the same exposure, the signed residual with its
// color scale, which pixels were used, and measured against fitted
// luminance along the row through the highlight. OpenCV draws it (privately).

#include <string>
#include <vector>

#include "ctfit/fit/fit_material.h"
#include "ctfit/fit/observation.h"

namespace ctfit {

// Writes the report to `path` (.png or .jpg) atomically. At most
// `max_rows` images are shown (the first ones); the picture says so.
void WriteFitReport(const std::string& path,
                    const std::vector<Observation>& observations,
                    const FitResult& result,
                    const PixelSelection& selection,
                    int max_rows = 8);

// Every image, `rows_per_page` to a picture: `path` (report.png) holds the
// first, report.2.png the next, and so on; each page's header says which
// images it shows. Returns the paths written.
std::vector<std::string> WriteFitReportPages(const std::string& path,
                                             const std::vector<Observation>& observations,
                                             const FitResult& result,
                                             const PixelSelection& selection,
                                             int rows_per_page = 8);

// The path of page `page` (1-based) of a report at `path`.
std::string ReportPagePath(const std::string& path, int page);

}  // namespace ctfit
