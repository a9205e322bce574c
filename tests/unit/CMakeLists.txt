# Build speed only: flags the asan preset adds to every test here (-O0; the
# suites' run time is the library's, which keeps the preset's level).
separate_arguments(probecal_test_flags UNIX_COMMAND "${PROBECAL_TEST_AND_APP_FLAGS}")
add_compile_options(${probecal_test_flags})

probecal_add_gtest(NAME csv_lines_test SOURCES csv_lines_test.cc
  LABELS unit LIBS probecal::probecal)
target_include_directories(csv_lines_test PRIVATE ${PROJECT_SOURCE_DIR}/src)
probecal_add_gtest(NAME csv_test SOURCES csv_test.cc
  LABELS unit LIBS probecal::probecal)
probecal_add_gtest(NAME points_csv_test SOURCES points_csv_test.cc
  LABELS unit LIBS probecal::probecal)
probecal_add_gtest(NAME applied_csv_test SOURCES applied_csv_test.cc
  LABELS unit LIBS probecal::probecal)
probecal_add_gtest(NAME dataset_test SOURCES dataset_test.cc
  LABELS unit LIBS probecal::probecal)

# The firmware-safe core.
probecal_add_gtest(NAME probe_model_test SOURCES probe_model_test.cc
  LABELS unit LIBS probecal::core)
probecal_add_gtest(NAME apply_test SOURCES apply_test.cc
  LABELS unit LIBS probecal::core)
probecal_add_gtest(NAME mixed_precision_test SOURCES mixed_precision_test.cc
  LABELS unit LIBS probecal::core probecal::core_c)
probecal_add_gtest(NAME core_check_test SOURCES core_check_test.cc
  LABELS unit LIBS probecal::core)
probecal_add_gtest(NAME core_jet_test SOURCES core_jet_test.cc
  LABELS unit LIBS probecal::core Ceres::ceres)

# As firmware builds it: no exceptions, no RTTI, no allocation at run time.
add_executable(core_firmware_test core_firmware_test.cc)
target_link_libraries(core_firmware_test PRIVATE probecal::core)
target_compile_options(core_firmware_test PRIVATE -fno-exceptions -fno-rtti)
add_test(NAME core_firmware_test COMMAND core_firmware_test)
set_tests_properties(core_firmware_test PROPERTIES LABELS unit)

# The core's compile-time refusals (core_guards_refused.cc): each test runs
# the compiler on a translation unit that includes the core in a refused
# configuration and passes only on the core's #error message; the control
# compiles it with both settings remedied as the messages say
# (-fno-finite-math-only, EIGEN_NO_DEBUG): the guards fire on nothing else.
get_target_property(core_guard_includes Eigen3::Eigen
  INTERFACE_INCLUDE_DIRECTORIES)
list(APPEND core_guard_includes ${PROJECT_SOURCE_DIR}/include)
list(TRANSFORM core_guard_includes PREPEND -I)
set(core_guard_compile ${CMAKE_CXX_COMPILER} -std=c++17 -fsyntax-only -Wfatal-errors
  ${core_guard_includes}
  ${CMAKE_CURRENT_SOURCE_DIR}/core_guards_refused.cc)
add_test(NAME core_refuses_fast_math
  COMMAND ${core_guard_compile} -ffast-math)
add_test(NAME core_refuses_eigen_first_with_asserts
  COMMAND ${core_guard_compile} -UNDEBUG -DPROBECAL_FIRMWARE
          -DPROBECAL_TEST_EIGEN_FIRST)
add_test(NAME core_guards_control
  COMMAND ${core_guard_compile} -ffast-math -fno-finite-math-only
          -DPROBECAL_FIRMWARE -DPROBECAL_TEST_EIGEN_FIRST -DEIGEN_NO_DEBUG)
set_tests_properties(core_refuses_fast_math PROPERTIES LABELS unit
  PASS_REGULAR_EXPRESSION "probecal core: compiled with -ffinite-math-only")
set_tests_properties(core_refuses_eigen_first_with_asserts PROPERTIES
  LABELS unit
  PASS_REGULAR_EXPRESSION "probecal core [(]PROBECAL_FIRMWARE[)]: Eigen was included before the core")
set_tests_properties(core_guards_control PROPERTIES LABELS unit)

# The C API from C.
add_executable(c_api_test c_api_test.c)
set_target_properties(c_api_test PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON
  LINKER_LANGUAGE CXX)
target_link_libraries(c_api_test PRIVATE probecal::core_c m)
# The structs have no implicit padding (c_api.h's layout).
target_compile_options(c_api_test PRIVATE
  $<$<C_COMPILER_ID:GNU,Clang>:-Wpadded -Werror=padded>)
add_test(NAME c_api_test COMMAND c_api_test)
set_tests_properties(c_api_test PROPERTIES LABELS unit)
# c_api.h's layout assertions as C99 (the negative-array form) with an odd
# capacity (the float struct's reserved_padding), and their refusal of a
# capacity beyond 255.
set(c_api_layout_compile ${CMAKE_C_COMPILER} -std=c99 -pedantic-errors
  -Wpadded -Werror -fsyntax-only -I${PROJECT_SOURCE_DIR}/include
  -x c ${PROJECT_SOURCE_DIR}/include/probecal/core/c_api.h)
add_test(NAME c_api_layout_c99
  COMMAND ${c_api_layout_compile} -DPROBECAL_C_MAX_ORIENTATIONS=3)
add_test(NAME c_api_layout_refuses_capacity
  COMMAND ${c_api_layout_compile} -DPROBECAL_C_MAX_ORIENTATIONS=256)
set_tests_properties(c_api_layout_c99 PROPERTIES LABELS unit)
set_tests_properties(c_api_layout_refuses_capacity PROPERTIES LABELS unit
  PASS_REGULAR_EXPRESSION "probecal_static_assert_max_orientations_in_1_to_255")

# Library: sphere fit and simulator.
probecal_add_gtest(NAME sphere_fit_test SOURCES sphere_fit_test.cc
  LABELS unit LIBS probecal::probecal)
probecal_add_gtest(NAME sphere_fit_moments_test SOURCES sphere_fit_moments_test.cc
  LABELS unit LIBS probecal::probecal)
probecal_add_gtest(NAME sphere_fit_algebraic_test SOURCES sphere_fit_algebraic_test.cc
  LABELS unit LIBS probecal::probecal)
probecal_add_gtest(NAME sphere_fit_geometric_test SOURCES sphere_fit_geometric_test.cc
  LABELS unit LIBS probecal::probecal)
probecal_add_gtest(NAME sphere_fit_fixed_radius_test SOURCES sphere_fit_fixed_radius_test.cc
  LABELS unit LIBS probecal::probecal)
probecal_add_gtest(NAME sphere_fit_refine_test SOURCES sphere_fit_refine_test.cc
  LABELS unit LIBS probecal::probecal)
probecal_add_gtest(NAME simulate_test SOURCES simulate_test.cc
  LABELS unit LIBS probecal::probecal)
probecal_add_gtest(NAME design_study_test SOURCES design_study_test.cc
  LABELS unit LIBS probecal::probecal)

# Calibration engine.
probecal_add_gtest(NAME sphere_residual_test SOURCES sphere_residual_test.cc
  LABELS unit LIBS probecal::probecal Ceres::ceres)
target_include_directories(sphere_residual_test PRIVATE ${PROJECT_SOURCE_DIR}/src)
probecal_add_gtest(NAME calibrate_test SOURCES calibrate_test.cc
  LABELS unit LIBS probecal::probecal)
# The engine's private units (src/calibration/), one mechanism each: the
# test of src/calibration/<unit>.cc is <unit>_test.cc.
foreach(unit problem stopping_rules ceres_solve normal_matrix covariance
    calibrate_once robust_fit)
  probecal_add_gtest(NAME ${unit}_test SOURCES ${unit}_test.cc
    LABELS unit LIBS probecal::probecal Ceres::ceres)
  target_include_directories(${unit}_test PRIVATE ${PROJECT_SOURCE_DIR}/src)
endforeach()
probecal_add_gtest(NAME evaluate_test SOURCES evaluate_test.cc
  LABELS unit LIBS probecal::probecal)
probecal_add_gtest(NAME adequacy_test SOURCES adequacy_test.cc
  LABELS unit LIBS probecal::probecal)
probecal_add_gtest(NAME plausibility_test SOURCES plausibility_test.cc
  LABELS unit LIBS probecal::probecal)
target_include_directories(plausibility_test PRIVATE ${PROJECT_SOURCE_DIR}/src)
probecal_add_gtest(NAME report_test SOURCES report_test.cc
  LABELS unit LIBS probecal::probecal)
probecal_add_gtest(NAME model_selection_test SOURCES model_selection_test.cc
  LABELS unit LIBS probecal::probecal)

# Optimizers.
probecal_add_gtest(NAME simplex_ga_test SOURCES simplex_ga_test.cc
  LABELS unit LIBS probecal::probecal)
probecal_add_gtest(NAME progressive_test SOURCES progressive_test.cc
  LABELS unit LIBS probecal::probecal)
target_include_directories(progressive_test PRIVATE ${PROJECT_SOURCE_DIR}/src)

# Files: calibration JSON, the core's struct, the C header export and the SVG
# report.
probecal_add_gtest(NAME strict_json_test SOURCES strict_json_test.cc
  LABELS unit LIBS probecal::probecal nlohmann_json::nlohmann_json)
target_include_directories(strict_json_test PRIVATE ${PROJECT_SOURCE_DIR}/src)
probecal_add_gtest(NAME json_schema_reader_test
  SOURCES json_schema_reader_test.cc
  LABELS unit LIBS probecal::probecal nlohmann_json::nlohmann_json)
target_include_directories(json_schema_reader_test PRIVATE
  ${PROJECT_SOURCE_DIR}/src)
probecal_add_gtest(NAME calibration_json_test SOURCES calibration_json_test.cc
  LABELS unit LIBS probecal::probecal)
probecal_add_gtest(NAME calibration_json_orientations_test
  SOURCES calibration_json_orientations_test.cc
  LABELS unit LIBS probecal::probecal nlohmann_json::nlohmann_json)
target_include_directories(calibration_json_orientations_test PRIVATE
  ${PROJECT_SOURCE_DIR}/src)
probecal_add_gtest(NAME core_calibration_test SOURCES core_calibration_test.cc
  LABELS unit LIBS probecal::probecal)
probecal_add_gtest(NAME c_header_export_test SOURCES c_header_export_test.cc
  LABELS unit LIBS probecal::probecal)
probecal_add_gtest(NAME xml_checker_test SOURCES xml_checker_test.cc
  LABELS unit)
foreach(svg_unit svg_writer svg_plot svg_report_header svg_residual_plots)
  probecal_add_gtest(NAME ${svg_unit}_test SOURCES ${svg_unit}_test.cc
    LABELS unit LIBS probecal::probecal)
  target_include_directories(${svg_unit}_test PRIVATE ${PROJECT_SOURCE_DIR}/src)
endforeach()
probecal_add_gtest(NAME svg_report_test SOURCES svg_report_test.cc
  LABELS unit LIBS probecal::probecal)

# Writing files whole or not at all, also under interruption.
probecal_add_gtest(NAME atomic_file_test SOURCES atomic_file_test.cc
  LABELS unit LIBS probecal::probecal)

# Build speed only: the GoogleTest suites here share one precompiled
# <gtest/gtest.h> (about 2 s of parsing a file). Nothing else goes in: a test
# may set Eigen's or the core's macros before it includes them. The header is
# compiled with xml_checker_test, which links GoogleTest alone: the others'
# compiles wait for that target, not for the library.
target_precompile_headers(xml_checker_test PRIVATE <gtest/gtest.h>)
get_property(unit_targets DIRECTORY PROPERTY BUILDSYSTEM_TARGETS)
foreach(target IN LISTS unit_targets)
  get_target_property(libs ${target} LINK_LIBRARIES)
  if("GTest::gtest_main" IN_LIST libs AND NOT target STREQUAL xml_checker_test)
    target_precompile_headers(${target} REUSE_FROM xml_checker_test)
  endif()
endforeach()
