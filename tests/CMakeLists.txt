# Test registration. Labels: `unit` (fast, one unit), `sim` (simulation
# suite), `package` (install tree and consumers), `cli` (the tool end to
# end), `docs` (citations), `firmware` (the core cross-built for Cortex-M4F and
# aarch64 and run there; the generic path on x86).
# `ctest -L unit` runs one suite alone.
# A cross build has no GoogleTest package for its target: it builds
# GoogleTest from source (libgtest-dev ships it in /usr/src/googletest).
set(PROBECAL_GTEST_SOURCE_DIR "" CACHE PATH
  "Build GoogleTest from these sources instead of find_package(GTest)")
if(PROBECAL_GTEST_SOURCE_DIR)
  set(BUILD_GMOCK OFF CACHE BOOL "" FORCE)
  set(INSTALL_GTEST OFF CACHE BOOL "" FORCE)
  add_subdirectory(${PROBECAL_GTEST_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/googletest EXCLUDE_FROM_ALL)
  if(NOT TARGET GTest::gtest_main)  # GoogleTest >= 1.11 defines it
    add_library(GTest::gtest_main ALIAS gtest_main)
  endif()
  # Built once per sub-build: -O1 compiles it in half the time of -O3.
  target_compile_options(gtest PRIVATE -O1)
  target_compile_options(gtest_main PRIVATE -O1)
else()
  find_package(GTest REQUIRED)
endif()
include(GoogleTest)

# probecal_add_gtest(NAME <name> SOURCES <files...> LABELS <labels...>
#                    [LIBS <targets...>])
function(probecal_add_gtest)
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;LABELS;LIBS" ${ARGN})
  add_executable(${ARG_NAME} ${ARG_SOURCES})
  target_link_libraries(${ARG_NAME} PRIVATE GTest::gtest_main ${ARG_LIBS})
  # tests/ for support/*.h, the helpers several suites share.
  target_include_directories(${ARG_NAME} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
                             ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(${ARG_NAME} PRIVATE
    PROBECAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    PROBECAL_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
  gtest_discover_tests(${ARG_NAME}
    PROPERTIES LABELS "${ARG_LABELS}"
    DISCOVERY_TIMEOUT 60)
endfunction()

# A core-only build (PROBECAL_CORE_ONLY) has the core's tests alone.
if(PROBECAL_CORE_ONLY)
  include(firmware/core_tests.cmake)
  return()
endif()

# The sanitizer preset runs `unit` and `cli` only (scripts/sanitize): it
# need not build the simulation suites (sim, studies) or the package
# consumers.
option(PROBECAL_BUILD_SIM_TESTS "Build the sim and package test labels" ON)

add_subdirectory(unit)
if(PROBECAL_BUILD_SIM_TESTS)
  add_subdirectory(sim)
  add_subdirectory(studies)
  add_subdirectory(package)
endif()
add_subdirectory(cli)
add_subdirectory(firmware)

# The project stands alone: no shipped file cites a file it does not ship.
add_test(NAME docs.citations
  COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/docs/check_citations.cmake)
set_tests_properties(docs.citations PROPERTIES LABELS docs)
