add_executable(fit_bench fit_bench.cc)
target_link_libraries(fit_bench PRIVATE ctfit ctfit_warnings)
add_executable(detect_bench detect_bench.cc)
target_link_libraries(detect_bench PRIVATE ctfit ctfit_warnings)
