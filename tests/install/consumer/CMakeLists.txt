# A project that uses an installed ctfit: what docs/library.md shows.
cmake_minimum_required(VERSION 3.20)
project(ctfit_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(ctfit 0.1 REQUIRED)
add_executable(consumer main.cc)
target_link_libraries(consumer PRIVATE ctfit::ctfit)
