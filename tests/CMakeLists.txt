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
  brdf/cook_torrance_test.cc)
ctfit_test(geometry_test geometry/sphere_test.cc)
ctfit_test(util_test util/parse_test.cc util/atomic_file_test.cc)
ctfit_test(image_test image/image_io_test.cc)
ctfit_test(render_test render/render_sphere_test.cc)
ctfit_test(fit_test fit/pixel_block_residual_test.cc fit/initialize_test.cc fit/round_trip_test.cc
  fit/peer_oracle_test.cc fit/covariance_test.cc fit/robust_loss_test.cc fit/light_fit_test.cc
  fit/coverage_test.cc)
ctfit_test(material_test material/material_json_test.cc)
ctfit_test(cli_test cli/cli_test.cc cli/bad_input_test.cc)
add_dependencies(cli_test ctfit_cli)
ctfit_test(detect_test detect/sphere_detector_test.cc detect/highlight_test.cc)
ctfit_test(real_photos_test data/real_photos_test.cc data/diligent_fit_test.cc)
