include(GoogleTest)

function(ctfit_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE ctfit ctfit_warnings GTest::gtest_main nlohmann_json::nlohmann_json)
  target_compile_definitions(${name} PRIVATE
    CTFIT_BINARY="$<TARGET_FILE:ctfit_cli>"
    CTFIT_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data"
    CTFIT_SHARED_PEERS="${PROJECT_SOURCE_DIR}/../shared/peers"
    CTFIT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
endfunction()

ctfit_test(brdf_test brdf/fresnel_test.cc brdf/beckmann_test.cc brdf/geometry_term_test.cc
  brdf/cook_torrance_test.cc brdf/model_test.cc brdf/ggx_test.cc brdf/smith_test.cc
  brdf/schlick_test.cc brdf/gltf_pbr_test.cc brdf/cook_torrance_2_test.cc)
ctfit_test(geometry_test geometry/sphere_test.cc)
ctfit_test(util_test util/parse_test.cc util/atomic_file_test.cc)
ctfit_test(image_test image/image_io_test.cc image/primaries_test.cc)
ctfit_test(render_test render/render_sphere_test.cc)
ctfit_test(fit_test fit/pixel_block_residual_test.cc fit/initialize_test.cc fit/round_trip_test.cc
  fit/peer_oracle_test.cc fit/covariance_test.cc fit/robust_loss_test.cc fit/light_fit_test.cc
  fit/coverage_test.cc fit/aggregation_test.cc fit/colored_specular_test.cc fit/footprint_test.cc
  fit/verdict_coverage_test.cc fit/verdicts_test.cc fit/gltf_fit_test.cc fit/two_lobe_fit_test.cc
  fit/model_choice_test.cc fit/pixel_use_test.cc fit/gram_root_cost_test.cc)
ctfit_test(report_test report/fit_report_test.cc)
ctfit_test(material_test material/material_json_test.cc)
ctfit_test(capture_test capture/capture_test.cc)
ctfit_test(app_test app/reference_test.cc)
ctfit_test(cli_test cli/cli_test.cc cli/bad_input_test.cc cli/command_line_test.cc
  cli/colour_space_test.cc cli/report_test.cc cli/reference_cli_test.cc)
add_dependencies(cli_test ctfit_cli)
ctfit_test(batch_test cli/batch_test.cc)
add_dependencies(batch_test ctfit_cli)
# The Python module (tests/python, unittest): Python.Bindings, Python.Dask.
if(CTFIT_PYTHON)
  foreach(suite Bindings Dask)
    string(TOLOWER ${suite} file)
    add_test(NAME Python.${suite} COMMAND ${PYTHON_EXECUTABLE} -m unittest -v test_${file}
      WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/python)
    set_tests_properties(Python.${suite} PROPERTIES TIMEOUT 900 SKIP_REGULAR_EXPRESSION "skipped '"
      ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;CTFIT_BINARY=$<TARGET_FILE:ctfit_cli>")
  endforeach()
endif()
ctfit_test(detect_test detect/sphere_detector_test.cc detect/highlight_test.cc
  detect/ordinary_photos_test.cc detect/sphere_evidence_test.cc detect/edge_model_test.cc
  detect/hough_test.cc detect/cut_sphere_test.cc detect/lambert_comparison_test.cc)
# The Hough test sets the detector's internal transform beside OpenCV's.
target_link_libraries(detect_test PRIVATE opencv_core opencv_imgproc)
ctfit_test(real_photos_test data/real_photos_test.cc data/diligent_fit_test.cc)

# Fuzz targets (tests/fuzz): every build replays each over its corpus and
# its regressions (inputs fuzzing once found a bug with); with CTFIT_FUZZ the
# libFuzzer executables are built too (scripts/fuzz runs them).
foreach(target material_json vectors_file image_read)
  add_executable(fuzz_replay_${target} fuzz/fuzz_${target}.cc fuzz/replay_main.cc)
  target_link_libraries(fuzz_replay_${target} PRIVATE ctfit ctfit_warnings)
  set(inputs ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/${target})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/regressions/${target})
    list(APPEND inputs ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/regressions/${target})
  endif()
  add_test(NAME Fuzz.replay_${target} COMMAND fuzz_replay_${target} ${inputs})
  set_tests_properties(Fuzz.replay_${target} PROPERTIES ENVIRONMENT "CTFIT_FUZZ_TMP=${CMAKE_CURRENT_BINARY_DIR}")
  if(CTFIT_FUZZ)
    add_executable(fuzz_${target} fuzz/fuzz_${target}.cc)
    target_link_libraries(fuzz_${target} PRIVATE ctfit ctfit_warnings)
    target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  endif()
endforeach()
add_subdirectory(external/blender)
ctfit_test(export_test export/conversion_test.cc export/export_cli_test.cc
  export/blender_principled_test.cc)
add_dependencies(export_test ctfit_cli)
# Test tools scripts/setup installs outside the build (the glTF validator).
target_compile_definitions(export_test PRIVATE CTFIT_TOOLS_DIR="${PROJECT_SOURCE_DIR}/.tools")
add_subdirectory(external/threejs)  # three.js renders of the glTF exports (External.ThreeJs.*)

# The installed package, used by another CMake project. Not in sanitizer
# builds: their static libraries need -fsanitize at the consumer's link, which
# an installed package must not impose.
if(NOT CTFIT_SANITIZE AND NOT CTFIT_FUZZ)
  add_test(NAME Install.ConsumerBuildsAgainstTheInstalledPackage
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install/consumer_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
endif()

# The hygiene rules a compiler does not check (docs/architecture.md): format,
# function length, no issue numbers in comments.
add_test(NAME Hygiene.FormatFunctionLengthComments
  COMMAND python3 ${PROJECT_SOURCE_DIR}/scripts/check-hygiene
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
