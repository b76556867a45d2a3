#pragma once
// A capture made of numpy arrays (Python's ctfit.fit with arrays): the
// images, their lights and intensities, and a mask, checked as
// ResolveCapture and LoadCapture check files.

#include <pybind11/numpy.h>

#include <optional>

#include "ctfit/app/fit_job.h"
#include "ctfit/capture/capture.h"

namespace ctfit::python {

// `lights`: 3 values (one light for all) or N x 3, toward the light, camera
// frame; none where the job fits the lights. `intensities`: N x 3 or 3,
// positive. Throws UsageError naming the argument.
Capture CaptureFromArrays(const FitJobOptions& job,
                          const std::vector<pybind11::array>& images,
                          const std::optional<pybind11::array>& lights,
                          const std::optional<pybind11::array>& intensities,
                          const std::optional<pybind11::array>& mask);

}  // namespace ctfit::python
