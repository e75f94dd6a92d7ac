cmake_minimum_required(VERSION 3.22)
project(ident VERSION 0.1.0 LANGUAGES CXX)

include(CTest)  # defines BUILD_TESTING

option(IDENT_BUILD_BENCHMARKS "Build the Google Benchmark targets" ON)
option(IDENT_SANITIZE "Build everything with AddressSanitizer and UBSan" OFF)
option(IDENT_FUZZ "Build the libFuzzer targets (clang; implies sanitizers)" OFF)

# Sanitizers apply to every target of ours, so that a report points into the
# code that misbehaved; UBSan findings abort instead of printing and going on.
if(IDENT_SANITIZE OR IDENT_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
  # Under ASan Eigen stops trusting glibc's 16-byte malloc alignment and
  # switches to its own aligned allocator, while the prebuilt libceres.a
  # keeps plain malloc: Eigen objects that cross between the two (Ceres'
  # covariance, GradientChecker results) are then freed by the wrong one.
  # glibc and ASan both return 16-byte aligned blocks, so say so.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()
if(IDENT_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "IDENT_FUZZ needs clang (libFuzzer), got ${CMAKE_CXX_COMPILER_ID}")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()


if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(CLI11 CONFIG REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(urdfdom REQUIRED)
# urdfdom reports parse errors through console_bridge (a dependency of
# liburdfdom-dev); the URDF reader captures them for its one-line message.
find_library(IDENT_CONSOLE_BRIDGE_LIBRARY console_bridge REQUIRED)
# urdfdom writes URDF through TinyXML (a dependency of liburdfdom-dev).
find_library(IDENT_TINYXML_LIBRARY tinyxml REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
# Ceres: excitation design, robust and physically consistent fits (in few
# translation units: excitation_design.cc, robust_fit.cc).
find_package(Ceres 2.1 REQUIRED)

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

if(IDENT_FUZZ)
  add_subdirectory(tests/fuzz)
elseif(BUILD_TESTING)
  add_subdirectory(tests)
endif()
if(IDENT_BUILD_BENCHMARKS AND NOT IDENT_FUZZ)
  add_subdirectory(benchmarks)
endif()
