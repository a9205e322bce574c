# The core's unit tests in a core-only build (PROBECAL_CORE_ONLY): those that
# need Eigen and GoogleTest alone, built from tests/unit's sources as
# tests/unit/CMakeLists.txt builds them. The firmware label's cross builds
# (aarch64 under qemu-aarch64, the generic path with -march=x86-64-v3) run
# them. Included by tests/CMakeLists.txt, after probecal_add_gtest.
set(_unit ${CMAKE_CURRENT_SOURCE_DIR}/unit)
foreach(_test probe_model_test apply_test)
  probecal_add_gtest(NAME ${_test} SOURCES ${_unit}/${_test}.cc
    LABELS unit LIBS probecal::core)
  target_include_directories(${_test} PRIVATE ${_unit})
endforeach()
# probe_model_test's round trip expects MatrixFromParameters to give the same
# bits for the same parameters at two call sites. With FMA (x86-64-v3,
# aarch64) GCC's default -ffp-contract=fast may fuse the two inlined copies
# differently (it does on x86-64-v3), so the test is built without
# contraction; the core itself keeps the compiler's default.
target_compile_options(probe_model_test PRIVATE -ffp-contract=off)

add_executable(core_firmware_test ${_unit}/core_firmware_test.cc)
target_link_libraries(core_firmware_test PRIVATE probecal::core)
target_compile_options(core_firmware_test PRIVATE -fno-exceptions -fno-rtti)
add_test(NAME core_firmware_test COMMAND core_firmware_test)

add_executable(c_api_test ${_unit}/c_api_test.c)
set_target_properties(c_api_test PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON
  LINKER_LANGUAGE CXX)
target_link_libraries(c_api_test PRIVATE probecal::core_c m)
add_test(NAME c_api_test COMMAND c_api_test)
set_tests_properties(core_firmware_test c_api_test PROPERTIES LABELS unit)

include(${CMAKE_CURRENT_LIST_DIR}/harness/harness.cmake)
