# Library targets, one per folder of include/ctfit (see ../shared/STYLE.md).
set(CTFIT_INCLUDE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:include>)

# The model: pure templates over the scalar type, Eigen only.
add_library(ctfit_brdf INTERFACE)
target_include_directories(ctfit_brdf INTERFACE ${CTFIT_INCLUDE})
target_link_libraries(ctfit_brdf INTERFACE Eigen3::Eigen)
add_library(ctfit::brdf ALIAS ctfit_brdf)

function(ctfit_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  add_library(ctfit_${name} STATIC ${ARG_SOURCES})
  target_include_directories(ctfit_${name} PUBLIC ${CTFIT_INCLUDE})
  target_link_libraries(ctfit_${name} PUBLIC ${ARG_PUBLIC} PRIVATE ctfit_warnings ${ARG_PRIVATE})
  add_library(ctfit::${name} ALIAS ctfit_${name})
endfunction()

ctfit_library(util SOURCES util/atomic_file.cc util/parse.cc util/vectors_file.cc PUBLIC Eigen3::Eigen)
ctfit_library(geometry SOURCES geometry/sphere.cc PUBLIC Eigen3::Eigen)
ctfit_library(image SOURCES image/image_io.cc image/primaries.cc image/tone_map.cc PUBLIC ctfit_util PRIVATE OpenImageIO::OpenImageIO)
ctfit_library(material SOURCES material/material.cc PUBLIC ctfit_brdf ctfit_geometry)
ctfit_library(render SOURCES render/render_sphere.cc PUBLIC ctfit_material ctfit_image)
ctfit_library(fit
  SOURCES fit/observation.cc fit/pixel_samples.cc fit/pixel_use.cc fit/large_selection.cc fit/initialize.cc fit/second_lobe_scan.cc fit/parameterization.cc fit/covariance.cc fit/material_problem.cc fit/geometry_uncertainty.cc fit/eta_decision.cc fit/signal_check.cc fit/fit_summary.cc fit/fit_state.cc fit/select.cc fit/start.cc fit/footprints.cc fit/eta_stage.cc fit/solve.cc fit/uncertainty.cc fit/diagnostics.cc fit/verdicts.cc fit/fit_material.cc fit/prediction.cc fit/model_choice.cc
  PUBLIC ctfit_material ctfit_image Ceres::ceres)
ctfit_library(detect
  SOURCES detect/circle_fit.cc detect/edge_model.cc detect/luminance_maps.cc detect/radial_refine.cc detect/rim_under_light.cc detect/proposals.cc
    detect/sphere_detector.cc detect/overlay.cc
    detect/highlight.cc detect/light_estimate.cc detect/sphere_evidence.cc
  PUBLIC ctfit_geometry ctfit_image Ceres::ceres PRIVATE opencv_core opencv_imgproc)
ctfit_library(report
  SOURCES report/fit_report.cc report/report_drawing.cc report/report_header.cc
    report/report_residuals.cc
  PUBLIC ctfit_fit PRIVATE opencv_core opencv_imgproc)
ctfit_library(export
  SOURCES export/conversion.cc export/writers.cc
  PUBLIC ctfit_material Ceres::ceres PRIVATE nlohmann_json::nlohmann_json)
# Export conversions and display composition: added to their folder's
# library here, so that those lines stay as they are.
target_sources(ctfit_export PRIVATE export/export_conversions.cc)
target_sources(ctfit_render PRIVATE render/compose.cc)
# JSON: a material's document in material/, and the documents that embed it
# beside what they serialise (fit results, render truth).
ctfit_library(material_json
  SOURCES material/material_json.cc
  PUBLIC ctfit_material PRIVATE nlohmann_json::nlohmann_json)
ctfit_library(fit_json
  SOURCES fit/fit_result_json.cc
  PUBLIC ctfit_fit ctfit_export ctfit_material_json nlohmann_json::nlohmann_json)
ctfit_library(render_json
  SOURCES render/render_truth_json.cc
  PUBLIC ctfit_render ctfit_material_json PRIVATE nlohmann_json::nlohmann_json)
# Loading pictures of a sphere with their lights, masks and intensities, and
# turning them into a fit's observations.
ctfit_library(capture
  SOURCES capture/resolve_capture.cc capture/load_capture.cc capture/capture_observations.cc
  PUBLIC ctfit_util ctfit_image ctfit_geometry ctfit_fit ctfit_detect)
# A fit from start to end (options, capture, sphere, fit, JSON) and batches
# of them: what the CLI, `ctfit batch` and the Python module all run.
ctfit_library(app
  SOURCES app/sphere_choice.cc app/fix_parameters.cc app/fit_job.cc app/reference.cc app/batch_manifest.cc
    app/batch.cc app/batch_summary.cc
  PUBLIC ctfit_capture ctfit_fit_json ctfit_report nlohmann_json::nlohmann_json)

# Everything, for applications.
add_library(ctfit INTERFACE)
target_link_libraries(ctfit INTERFACE ctfit_brdf ctfit_util ctfit_geometry ctfit_image
  ctfit_material ctfit_render ctfit_fit ctfit_detect ctfit_report ctfit_export ctfit_material_json
  ctfit_fit_json ctfit_render_json ctfit_capture ctfit_app)
add_library(ctfit::ctfit ALIAS ctfit)

add_executable(ctfit_cli cli/main.cc cli/cli_common.cc cli/render_command.cc cli/fit_command.cc
  cli/detect_command.cc cli/lights_command.cc cli/export_command.cc
  cli/preview_command.cc cli/command_line.cc cli/batch_command.cc)
set_target_properties(ctfit_cli PROPERTIES OUTPUT_NAME ctfit RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_link_libraries(ctfit_cli PRIVATE ctfit ctfit_warnings CLI11::CLI11 glog::glog nlohmann_json::nlohmann_json)

# The Python module: build/python/ctfit is the package (PYTHONPATH=build/python).
if(CTFIT_PYTHON)
  pybind11_add_module(ctfit_python MODULE NO_EXTRAS
    python/module.cc python/numpy_image.cc python/capture_from_arrays.cc)
  set_target_properties(ctfit_python PROPERTIES OUTPUT_NAME _ctfit CXX_VISIBILITY_PRESET hidden
    LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python/ctfit)
  target_link_libraries(ctfit_python PRIVATE ctfit ctfit_warnings)
  file(GLOB CTFIT_PYTHON_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/python/ctfit/*.py)
  set(copies)
  foreach(f ${CTFIT_PYTHON_FILES})
    get_filename_component(name ${f} NAME)
    set(copy ${PROJECT_BINARY_DIR}/python/ctfit/${name})
    add_custom_command(OUTPUT ${copy} COMMAND ${CMAKE_COMMAND} -E copy ${f} ${copy} DEPENDS ${f})
    list(APPEND copies ${copy})
  endforeach()
  add_custom_target(ctfit_python_files ALL DEPENDS ${copies})
  add_dependencies(ctfit_python ctfit_python_files)
  # Installed where Debian's python3 looks under the prefix
  # (/usr/local/lib/python3.11/dist-packages for the default prefix).
  if(PYTHON_VERSION_MAJOR)
    set(ctfit_site "lib/python${PYTHON_VERSION_MAJOR}.${PYTHON_VERSION_MINOR}/dist-packages")
  else()  # pybind11 found Python through FindPython: its version variables
    set(ctfit_site "lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages")
  endif()
  set(CTFIT_PYTHON_INSTALL_DIR "${ctfit_site}"
    CACHE STRING "Where `cmake --install` puts the Python package ctfit, under the prefix")
  install(TARGETS ctfit_python LIBRARY DESTINATION ${CTFIT_PYTHON_INSTALL_DIR}/ctfit)
  install(FILES ${CTFIT_PYTHON_FILES} DESTINATION ${CTFIT_PYTHON_INSTALL_DIR}/ctfit)
endif()

# Installation: libraries, headers, the ctfit binary and a CMake package, so
# another project writes find_package(ctfit) and links ctfit::ctfit
# (tests/install builds such a consumer against a temporary prefix).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
set(CTFIT_INSTALLED_TARGETS ctfit_brdf ctfit_util ctfit_geometry ctfit_image ctfit_material ctfit_render ctfit_fit
  ctfit_detect ctfit_report ctfit_export ctfit_material_json ctfit_fit_json ctfit_render_json
  ctfit_capture ctfit_app ctfit ctfit_warnings)
foreach(t ${CTFIT_INSTALLED_TARGETS})
  string(REPLACE "ctfit_" "" short ${t})
  if(NOT t STREQUAL "ctfit")
    set_target_properties(${t} PROPERTIES EXPORT_NAME ${short})
  endif()
endforeach()
install(TARGETS ${CTFIT_INSTALLED_TARGETS} EXPORT ctfitTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS ctfit_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/ctfit DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
  FILES_MATCHING PATTERN "*.h")
install(FILES ${PROJECT_BINARY_DIR}/include/ctfit/version.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/ctfit)
install(EXPORT ctfitTargets NAMESPACE ctfit:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ctfit)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/ctfitConfig.cmake.in
  ${PROJECT_BINARY_DIR}/ctfitConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ctfit)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/ctfitConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/ctfitConfig.cmake ${PROJECT_BINARY_DIR}/ctfitConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ctfit)
