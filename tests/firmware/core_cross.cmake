# The core's unit tests and the harness in a core-only sub-build of the
# project (tests/firmware/core_tests.cmake): configured with TOOLCHAIN and/or
# FLAGS (C and C++ flags, e.g. -march=x86-64-v3), GoogleTest built from
# GTEST_SOURCE when given; built, tested with ctest (under the toolchain's
# emulator), and the harness's output written to HARNESS_OUT.
#   cmake -DSOURCE_DIR= -DBUILD= [-DTOOLCHAIN=] [-DFLAGS=] [-DGTEST_SOURCE=]
#         [-DEMULATOR=] -DHARNESS_OUT= -P core_cross.cmake
include(${CMAKE_CURRENT_LIST_DIR}/sub_build.cmake)

set(args -DPROBECAL_CORE_ONLY=ON -DPROBECAL_BUILD_TESTS=ON
         -DPROBECAL_INSTALL=OFF -DCMAKE_BUILD_TYPE=Release)
if(TOOLCHAIN)
  list(APPEND args -DCMAKE_TOOLCHAIN_FILE=${TOOLCHAIN})
endif()
if(FLAGS)
  list(APPEND args "-DCMAKE_C_FLAGS=${FLAGS}" "-DCMAKE_CXX_FLAGS=${FLAGS}")
endif()
if(GTEST_SOURCE)
  list(APPEND args -DPROBECAL_GTEST_SOURCE_DIR=${GTEST_SOURCE})
endif()
sub_build(SOURCE ${SOURCE_DIR} BUILD ${BUILD} ARGS ${args})

execute_process(COMMAND ${CMAKE_CTEST_COMMAND} --test-dir ${BUILD} -j2
                        --output-on-failure
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
string(REGEX MATCH "[0-9]+% tests passed[^\n]*" summary "${out}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the core's tests in ${BUILD}:\n${out}")
endif()
message(STATUS "the core's tests in ${BUILD}: ${summary}")

separate_arguments(emulator UNIX_COMMAND "${EMULATOR}")
run_to_file(OUT ${HARNESS_OUT} COMMAND ${emulator} ${BUILD}/tests/firmware_harness)
