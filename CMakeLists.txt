cmake_minimum_required(VERSION 3.22)
project(probecal VERSION 0.1.0 LANGUAGES C CXX
  DESCRIPTION "Calibration of 3D analog scanning probes on coordinate measuring machines")

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# The firmware configuration: probecal::core and probecal::core_c alone, on
# Eigen alone (no Ceres, JSON or CLI11), e.g. with a toolchain of cmake/toolchains.
option(PROBECAL_CORE_ONLY
  "Build and install only probecal::core and probecal::core_c (needs Eigen only)" OFF)
if(PROBECAL_CORE_ONLY)
  set(_probecal_full OFF)
else()
  set(_probecal_full ON)
endif()
set(_probecal_tests_default ${PROJECT_IS_TOP_LEVEL})
if(CMAKE_SYSTEM_NAME STREQUAL "Generic")  # bare metal: nothing runs tests
  set(_probecal_tests_default OFF)
endif()
option(PROBECAL_BUILD_TESTS "Build the test suite" ${_probecal_tests_default})
option(PROBECAL_BUILD_APPS "Build the probecal command-line tool" ${_probecal_full})
option(PROBECAL_INSTALL "Generate install rules" ${PROJECT_IS_TOP_LEVEL})
option(PROBECAL_BUILD_BENCHMARKS "Build the benchmark suite (bench/)" OFF)
option(PROBECAL_USE_CCACHE "Use ccache when it is installed" ON)
option(PROBECAL_BUILD_FUZZERS
  "Build the libFuzzer targets of the file readers (fuzz/; clang only)" OFF)

if(PROBECAL_USE_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  find_program(PROBECAL_CCACHE ccache)
  if(PROBECAL_CCACHE)
    set(CMAKE_CXX_COMPILER_LAUNCHER "${PROBECAL_CCACHE}")
    set(CMAKE_C_COMPILER_LAUNCHER "${PROBECAL_CCACHE}")
  endif()
endif()

include(GNUInstallDirs)

# Every dependency is a Debian 12 package (scripts/setup installs them).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
if(PROBECAL_CORE_ONLY)
  foreach(_part APPS BENCHMARKS FUZZERS)
    if(PROBECAL_BUILD_${_part})
      message(FATAL_ERROR "PROBECAL_BUILD_${_part} needs the full library: "
        "configure without PROBECAL_CORE_ONLY")
    endif()
  endforeach()
else()
  find_package(nlohmann_json 3.10 REQUIRED)
  find_package(Ceres 2.0 REQUIRED)
  if(PROBECAL_BUILD_APPS)
    find_package(CLI11 2.0 REQUIRED)
  endif()
endif()

# --- probecal::core: the firmware-safe, header-only part (Eigen only) ------
add_library(probecal_core INTERFACE)
add_library(probecal::core ALIAS probecal_core)
set_target_properties(probecal_core PROPERTIES EXPORT_NAME core)
target_include_directories(probecal_core INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(probecal_core INTERFACE Eigen3::Eigen)
target_compile_features(probecal_core INTERFACE cxx_std_17)

# --- probecal::core_c: the C API over the core's apply path ---------------
# A C firmware build links this (or compiles core/c_api_impl.h into one of its
# own C++ translation units). Built without exceptions or RTTI, as firmware is.
add_library(probecal_core_c STATIC src/core/c_api.cc)
add_library(probecal::core_c ALIAS probecal_core_c)
set_target_properties(probecal_core_c PROPERTIES EXPORT_NAME core_c)
# Position-independent on hosted targets (it may go into a shared object);
# not on bare metal, where -fPIC would route every access through a GOT.
if(NOT CMAKE_SYSTEM_NAME STREQUAL "Generic")
  set_target_properties(probecal_core_c PROPERTIES POSITION_INDEPENDENT_CODE ON)
endif()
target_link_libraries(probecal_core_c PUBLIC probecal_core)
target_compile_options(probecal_core_c PRIVATE
  $<$<CXX_COMPILER_ID:GNU,Clang>:-fno-exceptions -fno-rtti -fno-math-errno>)

# The full library, the tool, benchmarks and fuzzers: not in a core-only build.
if(NOT PROBECAL_CORE_ONLY)
# --- probecal::probecal: datasets, I/O and (later) calibration -------------
add_library(probecal
  src/status.cc
  src/io/csv_lines.cc
  src/io/csv.cc
  src/io/csv_writer.cc
  src/io/applied_csv.cc
  src/io/points_csv.cc
  src/io/atomic_file.cc
  src/dataset.cc
  src/sphere_fit.cc
  src/sphere_fit/algebraic.cc
  src/sphere_fit/common.cc
  src/sphere_fit/fixed_radius.cc
  src/sphere_fit/geometric.cc
  src/sphere_fit/moments.cc
  src/sphere_fit/refine.cc
  src/simulation/simulate.cc
  src/simulation/design_study.cc
  src/io/truth_json.cc
  src/io/svg_writer.cc
  src/io/svg_plot.cc
  src/io/svg_report_header.cc
  src/io/svg_residual_plots.cc
  src/io/svg_report.cc
  src/calibration/adequacy.cc
  src/calibration/calibrate.cc
  src/calibration/calibrate_once.cc
  src/calibration/ceres_solve.cc
  src/calibration/covariance.cc
  src/calibration/normal_matrix.cc
  src/calibration/probe_noise_bias.cc
  src/calibration/problem.cc
  src/calibration/stopping_rules.cc
  src/calibration/names.cc
  src/calibration/initial_guess.cc
  src/calibration/plausibility.cc
  src/calibration/model_selection.cc
  src/calibration/report.cc
  src/calibration/evaluate.cc
  src/calibration/progressive.cc
  src/calibration/robust_fit.cc
  src/calibration/simplex_ga_solver.cc
  src/io/calibration_json.cc
  src/io/calibration_json_orientations.cc
  src/io/calibration_json_reader.cc
  src/io/strict_json.cc
  src/io/json_schema_reader.cc
  src/io/core_calibration.cc
  src/io/c_header_export.cc
  src/io/matrix_text.cc
  src/optimizers/simplex_ga.cc
)
add_library(probecal::probecal ALIAS probecal)
set_target_properties(probecal PROPERTIES EXPORT_NAME probecal
  POSITION_INDEPENDENT_CODE ON)
target_include_directories(probecal PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(probecal PUBLIC probecal_core
  PRIVATE nlohmann_json::nlohmann_json Ceres::ceres)
target_compile_options(probecal PRIVATE
  $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic>)

if(PROBECAL_BUILD_APPS)
  add_subdirectory(apps/probecal)
endif()

if(PROBECAL_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

if(PROBECAL_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "PROBECAL_BUILD_FUZZERS needs clang (libFuzzer), not "
      "${CMAKE_CXX_COMPILER_ID}: configure with CC=clang-14 CXX=clang++-14, "
      "as scripts/fuzz does")
  endif()
  add_subdirectory(fuzz)
endif()
endif()

if(PROBECAL_INSTALL)
  include(cmake/probecalInstall.cmake)
endif()

if(PROBECAL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
