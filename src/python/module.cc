// The Python module ctfit's compiled part, _ctfit: fits from files or numpy
// arrays, detection, rendering, material files and batch captures, each a
// call into the library with the GIL released while it works. Errors become
// ValueError (usage), OSError (files) and ctfit.FitError (no usable fit),
// with the CLI's one-line message. python/ctfit/__init__.py is the API.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "capture_from_arrays.h"
#include "ctfit/app/batch.h"
#include "ctfit/app/errors.h"
#include "ctfit/app/fit_job.h"
#include "ctfit/image/image_io.h"
#include "ctfit/material/material_json.h"
#include "ctfit/render/render_sphere.h"
#include "ctfit/util/atomic_file.h"
#include "ctfit/version.h"
#include "numpy_image.h"

namespace py = pybind11;
using nlohmann::json;

namespace ctfit::python {
namespace {

FitJobOptions Job(const std::string& options_json) {
  FitJobOptions job;
  TranslateErrors([&] { job = JobFromManifestObject(json::parse(options_json), ""); });
  return job;
}

// A fit of files: images and lights as ctfit fit takes them.
std::string FitFiles(const std::string& options_json) {
  const FitJobOptions job = Job(options_json);
  if (job.images.empty() && job.dataset.empty())
    throw UsageError("images: none given (paths, arrays, or dataset=FOLDER)");
  py::gil_scoped_release release;
  return RunFitJob(job).text;
}

std::string FitArrays(const std::string& options_json,
                      const std::vector<py::array>& images,
                      const std::optional<py::array>& lights,
                      const std::optional<py::array>& intensities,
                      const std::optional<py::array>& mask) {
  const FitJobOptions job = Job(options_json);
  Capture capture;
  TranslateErrors([&] { capture = CaptureFromArrays(job, images, lights, intensities, mask); });
  std::string text;
  {
    py::gil_scoped_release release;
    text = FitCapture(job, capture).text;
    capture = Capture();  // the arrays' references go while the GIL is free to take
  }
  return text;
}

// Where the pixels of each image of the capture fit_arrays would fit live,
// for a test that float32 arrays are read in place.
std::vector<uintptr_t> PixelAddresses(const std::string& options_json,
                                      const std::vector<py::array>& images) {
  const FitJobOptions job = Job(options_json);
  Capture capture;
  TranslateErrors([&] {
    capture = CaptureFromArrays(
        job, images, py::array(py::cast(std::vector<double>{0, 0, 1})), std::nullopt, std::nullopt);
  });
  std::vector<uintptr_t> out;
  for (const auto& image : capture.images) out.push_back(uintptr_t(image->rgb.data()));
  return out;
}

py::list Detect(const py::array& image, double min_confidence) {
  const std::shared_ptr<Image> picture = ImageFromArray(image, {}, "image");
  DetectOptions options;
  options.min_confidence = min_confidence;
  std::vector<DetectedSphere> found;
  {
    py::gil_scoped_release release;
    TranslateErrors([&] { found = DetectSpheres(*picture, options); });
  }
  py::list out;
  for (const DetectedSphere& s : found) {
    py::dict d;
    d["circle"] = py::make_tuple(s.circle.cx_px, s.circle.cy_px, s.circle.radius_px);
    d["confidence"] = s.confidence;
    d["score"] = s.score;
    d["residual_px"] = s.residual_px;
    d["edge_points"] = s.edge_points;
    d["circle_sigma_px"] = py::make_tuple(std::sqrt(s.circle_covariance(0, 0)),
                                          std::sqrt(s.circle_covariance(1, 1)),
                                          std::sqrt(s.circle_covariance(2, 2)));
    out.append(d);
  }
  return out;
}

py::array_t<float> Render(const std::string& material_json,
                          const std::string& label,
                          const std::array<double, 3>& light,
                          int width,
                          int height,
                          const std::array<double, 3>& circle,
                          int supersamples) {
  Image image;
  {
    py::gil_scoped_release release;
    TranslateErrors([&] {
      const Material material = ParseMaterialJson(material_json, label);
      RenderOptions options;
      options.width = width;
      options.height = height;
      options.circle = {circle[0], circle[1], circle[2]};
      options.light = {light[0], light[1], light[2]};
      options.supersamples = supersamples;
      options.Check();
      image = RenderSphere(material, options);
    });
  }
  return ArrayFromImage(image);
}

py::array_t<float> ReadImageArray(const std::string& path, const std::string& colorspace) {
  Image image;
  {
    py::gil_scoped_release release;
    TranslateErrors([&] {
      ReadOptions options;
      options.colorspace = ParseColorspace(colorspace);
      image = ReadImage(path, options);
    });
  }
  return ArrayFromImage(image);
}

void CheckMaterial(const std::string& text, const std::string& label) {
  TranslateErrors([&] { ParseMaterialJson(text, label); });
}

void WriteText(const std::string& path, const std::string& text) {
  TranslateErrors([&] {
    CheckOutputPath(path);
    WriteTextFileAtomically(path, text);
  });
}

BatchOptions Options(const std::string& out_dir, int jobs, bool resume) {
  BatchOptions options;
  options.out_dir = out_dir;
  options.jobs = jobs;
  options.resume = resume;
  return options;
}

std::vector<BatchEntry> Entries(const std::string& manifest) {
  std::vector<BatchEntry> entries;
  TranslateErrors([&] { entries = ReadManifest(manifest); });
  return entries;
}

// One capture of a manifest, as a Dask task runs it: its outcome's JSON.
std::string RunEntry(const std::string& manifest,
                     size_t index,
                     const std::string& out_dir,
                     bool resume,
                     int threads) {
  const std::vector<BatchEntry> entries = Entries(manifest);
  if (index >= entries.size()) throw UsageError(manifest + ": no capture " + std::to_string(index));
  py::gil_scoped_release release;
  return RunBatchEntry(entries[index], Options(out_dir, 1, resume), threads).dump();
}

std::vector<std::string> RunAll(const std::string& manifest,
                                const std::string& out_dir,
                                int jobs,
                                bool resume) {
  const std::vector<BatchEntry> entries = Entries(manifest);
  std::vector<CaptureOutcome> outcomes;
  {
    py::gil_scoped_release release;
    TranslateErrors([&] { outcomes = RunBatch(entries, Options(out_dir, jobs, resume), {}); });
  }
  std::vector<std::string> out;
  for (const CaptureOutcome& o : outcomes) out.push_back(o.dump());
  return out;
}

void WriteSummary(const std::string& out_dir, const std::vector<std::string>& outcomes) {
  std::vector<CaptureOutcome> rows;
  for (const std::string& o : outcomes) rows.push_back(json::parse(o));
  TranslateErrors([&] { WriteBatchSummary(out_dir, rows); });
}

}  // namespace
}  // namespace ctfit::python

PYBIND11_MODULE(_ctfit, m) {
  using namespace ctfit::python;
  m.doc() = "ctfit's compiled part; use the ctfit package (python/ctfit/__init__.py)";
  m.attr("__version__") = ctfit::kCtfitVersion;
  static py::exception<ctfit::FitFailure> fit_error(m, "FitError", PyExc_RuntimeError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const ctfit::FitFailure& e) {
      PyErr_SetString(fit_error.ptr(), ctfit::OneLine(e.what()).c_str());
    } catch (const std::invalid_argument& e) {
      PyErr_SetString(PyExc_ValueError, ctfit::OneLine(e.what()).c_str());
    } catch (const ctfit::FileError& e) {
      PyErr_SetString(PyExc_OSError, ctfit::OneLine(e.what()).c_str());
    }
  });
  m.def("fit_files", &FitFiles, py::arg("options_json"));
  m.def("fit_arrays",
        &FitArrays,
        py::arg("options_json"),
        py::arg("images"),
        py::arg("lights"),
        py::arg("intensities"),
        py::arg("mask"));
  m.def("pixel_addresses", &PixelAddresses, py::arg("options_json"), py::arg("images"));
  m.def("detect", &Detect, py::arg("image"), py::arg("min_confidence"));
  m.def("render",
        &Render,
        py::arg("material_json"),
        py::arg("label"),
        py::arg("light"),
        py::arg("width"),
        py::arg("height"),
        py::arg("circle"),
        py::arg("supersamples"));
  m.def("read_image", &ReadImageArray, py::arg("path"), py::arg("colorspace") = "auto");
  m.def("check_material", &CheckMaterial, py::arg("text"), py::arg("label"));
  m.def("write_text", &WriteText, py::arg("path"), py::arg("text"));
  m.def("manifest_size", [](const std::string& manifest) { return Entries(manifest).size(); });
  m.def("run_batch_entry",
        &RunEntry,
        py::arg("manifest"),
        py::arg("index"),
        py::arg("out_dir"),
        py::arg("resume"),
        py::arg("threads"));
  m.def("run_batch",
        &RunAll,
        py::arg("manifest"),
        py::arg("out_dir"),
        py::arg("jobs"),
        py::arg("resume"));
  m.def("write_batch_summary", &WriteSummary, py::arg("out_dir"), py::arg("outcomes"));
  m.attr("default_min_confidence") = ctfit::kDefaultMinConfidence;
}
