cmake_minimum_required(VERSION 3.22)
project(ident VERSION 0.1.0 LANGUAGES CXX)

include(CTest)  # defines BUILD_TESTING

option(IDENT_BUILD_BENCHMARKS "Build the Google Benchmark targets" ON)


if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(CLI11 CONFIG REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(urdfdom REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

# SuiteSparse 5.12 on Debian ships no CMake package: find SPQR and CHOLMOD.
find_path(IDENT_SUITESPARSE_INCLUDE_DIR SuiteSparseQR.hpp
          PATH_SUFFIXES suitesparse REQUIRED)
find_library(IDENT_SPQR_LIBRARY spqr REQUIRED)
find_library(IDENT_CHOLMOD_LIBRARY cholmod REQUIRED)
find_library(IDENT_SUITESPARSECONFIG_LIBRARY suitesparseconfig REQUIRED)

set(IDENT_WARNINGS -Wall -Wextra)


add_subdirectory(ident)
add_subdirectory(excitation)
add_subdirectory(reports)

if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
if(IDENT_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
