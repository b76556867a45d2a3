add_executable(fit_bench fit_bench.cc)
target_link_libraries(fit_bench PRIVATE ctfit ctfit_warnings)
