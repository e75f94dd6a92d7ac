cmake_minimum_required(VERSION 3.22)
project(ident VERSION 0.1.0 LANGUAGES CXX)

include(CTest)  # defines BUILD_TESTING

option(IDENT_BUILD_BENCHMARKS "Build the Google Benchmark targets" ON)
option(IDENT_SANITIZE "Build everything with AddressSanitizer and UBSan" OFF)
option(IDENT_FUZZ "Build the libFuzzer targets (clang; implies sanitizers)" OFF)
# The Python module needs its libraries position-independent; a sanitizer
# build cannot be loaded into a plain python3.
if(IDENT_SANITIZE OR IDENT_FUZZ)
  set(IDENT_PYTHON_DEFAULT OFF)
else()
  set(IDENT_PYTHON_DEFAULT ON)
endif()
option(IDENT_BUILD_PYTHON "Build the Python module (pybind11)" ${IDENT_PYTHON_DEFAULT})
if(IDENT_BUILD_PYTHON)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
endif()

# Sanitizers apply to every target of ours, so that a report points into the
# code that misbehaved; UBSan findings abort instead of printing and going on.
# UBSan's null, object-size, alignment and pointer-overflow checks are left
# out: ASan already reports the bad accesses they guard (a null dereference,
# an access past an object) and Eigen asserts its own alignment, while they
# made up 40 % of the compile time of the Eigen-heavy units (dense_svd.cc:
# 123 s -> 65 s; consistent_fit.cc: 99 s -> 61 s).
if(IDENT_SANITIZE OR IDENT_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all
                      -fno-sanitize=null,object-size,alignment,pointer-overflow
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
# Collision meshes as description packages ship them (STL, OBJ, COLLADA):
# assimp reads them all; qhull gives their convex hulls, to which the
# self-collision capsules are fitted and against which a design is checked.
find_package(assimp REQUIRED)
find_package(Qhull REQUIRED)
# MJCF models are read through MuJoCo's own compiler (defaults, classes,
# meshes, inertias from geoms mean what they mean in MuJoCo), and the
# MJCF the toolkit writes is checked against MuJoCo's dynamics in tests.
find_package(mujoco 2.2 REQUIRED)
# ROS 2 bags: rosbag2's SQLite 3 storage (libsqlite3-dev), and MCAP files,
# whose chunks rosbag2 compresses with zstd or lz4 (libzstd-dev,
# liblz4-dev: the LZ4 frame format).
find_package(SQLite3 REQUIRED)
find_library(IDENT_ZSTD_LIBRARY zstd REQUIRED)
find_library(IDENT_LZ4_LIBRARY lz4 REQUIRED)
# Streaming identification parses the next block on another thread.
find_package(Threads REQUIRED)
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
# Eigen and the standard headers cost every unit 2-8 s of parsing before
# its own code: they are precompiled once for the libraries (by ident, the
# others reuse it) and once for the command-line mains (tests/ has its own).
set(IDENT_LIBRARY_HEADERS <Eigen/Dense> <algorithm> <cmath> <functional>
    <limits> <memory> <optional> <random> <sstream> <string> <vector>)


# The include direction of DESIGN.md (front ends -> tasks -> reports ->
# excitation -> ident, and inside ident/ estimation -> logs -> dynamics ->
# model -> support), checked at every build before anything compiles.
add_custom_target(check_layers ALL
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -P ${PROJECT_SOURCE_DIR}/cmake/check_layers.cmake
  COMMENT "Checking the include direction of the layers" VERBATIM)

add_subdirectory(ident)
add_dependencies(ident check_layers)
add_subdirectory(excitation)
add_subdirectory(reports)
add_subdirectory(tasks)
add_subdirectory(cli)
if(IDENT_BUILD_PYTHON)
  # Debian's interpreter, the one python3-numpy and python3-pytest are for
  # (a pyenv or venv python3 earlier in PATH may lack them).
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python3 COMPONENTS Interpreter Development REQUIRED)
  find_package(pybind11 CONFIG REQUIRED)
  add_subdirectory(python)
endif()

# `cmake --install build --prefix P`: the executables, the static
# libraries, their headers and the CMake package (find_package(ident)).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS robot simulate identify excite
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS ident excitation reports tasks EXPORT identTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
# Only the public headers: internal/ folders hold the plumbing, which a
# consumer cannot reach (no public header includes it: cmake/check_layers).
foreach(dir ident excitation reports tasks)
  install(DIRECTORY ${dir}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/${dir}
          FILES_MATCHING PATTERN "*.h" PATTERN "internal" EXCLUDE)
endforeach()
set(IDENT_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/ident)
install(EXPORT identTargets NAMESPACE ident:: DESTINATION ${IDENT_CMAKE_DIR})
configure_package_config_file(cmake/identConfig.cmake.in
  ${PROJECT_BINARY_DIR}/identConfig.cmake INSTALL_DESTINATION ${IDENT_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/identConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/identConfig.cmake
              ${PROJECT_BINARY_DIR}/identConfigVersion.cmake
        DESTINATION ${IDENT_CMAKE_DIR})

if(IDENT_FUZZ)
  add_subdirectory(tests/fuzz)
elseif(BUILD_TESTING)
  add_subdirectory(tests)
endif()
if(IDENT_BUILD_BENCHMARKS AND NOT IDENT_FUZZ)
  add_subdirectory(benchmarks)
endif()
