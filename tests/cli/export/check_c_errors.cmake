# The exported header's compile-time guards: a C file including it compiles
# against the C API it was exported for, and fails with the header's #error
# message against a c_api.h of another PROBECAL_C_API_VERSION (or none), with
# a PROBECAL_C_MAX_ORIENTATIONS below its orientations, or as C++.
#
#   cmake -DPROBECAL=exe -DC_COMPILER=cc -DCXX_COMPILER=c++
#         -DINCLUDE_DIR=dir -DCAL=cal.json -DORIENTATIONS=n -DWORK=dir
#         -P check_c_errors.cmake
cmake_minimum_required(VERSION 3.22)
file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}/fake1/probecal/core" "${WORK}/fake0/probecal/core")
execute_process(COMMAND "${PROBECAL}" export "${CAL}" --format c-header
                        -o "${WORK}/probe_cal.h"
  RESULT_VARIABLE code ERROR_VARIABLE err)
if(NOT code EQUAL 0)
  message(FATAL_ERROR "export failed (${code}): ${err}")
endif()
file(WRITE "${WORK}/use.c" "#include \"probe_cal.h\"\n"
  "const void* use(void) { return &PROBECAL_CALIBRATION; }\n")
# c_api.h as older probecals shipped it: version 2 (one frame), version 1,
# and before that none.
file(READ "${INCLUDE_DIR}/probecal/core/c_api.h" api)
string(REGEX REPLACE "#define PROBECAL_C_API_VERSION [0-9]+"
       "#define PROBECAL_C_API_VERSION 2" api_v2 "${api}")
string(REGEX REPLACE "#define PROBECAL_C_API_VERSION [0-9]+"
       "#define PROBECAL_C_API_VERSION 1" api_v1 "${api}")
string(REGEX REPLACE "#define PROBECAL_C_API_VERSION [0-9]+" "" api_v0 "${api}")
if(api_v1 STREQUAL api OR api_v0 STREQUAL api)
  message(FATAL_ERROR "c_api.h defines no PROBECAL_C_API_VERSION to edit")
endif()
file(WRITE "${WORK}/fake2/probecal/core/c_api.h" "${api_v2}")
file(WRITE "${WORK}/fake1/probecal/core/c_api.h" "${api_v1}")
file(WRITE "${WORK}/fake0/probecal/core/c_api.h" "${api_v0}")

# compile(<name> <expected regex or OK> <compiler> <args>...)
function(compile name expect compiler)
  execute_process(COMMAND "${compiler}" ${ARGN} "-I${WORK}" -fsyntax-only
    RESULT_VARIABLE code OUTPUT_VARIABLE out ERROR_VARIABLE err)
  message("${name}: exit ${code}\n${out}${err}")
  if(expect STREQUAL "OK")
    if(NOT code EQUAL 0)
      message(FATAL_ERROR "${name}: expected to compile")
    endif()
  elseif(code EQUAL 0)
    message(FATAL_ERROR "${name}: compiled; expected the #error ${expect}")
  elseif(NOT err MATCHES "${expect}")
    message(FATAL_ERROR "${name}: the error does not match ${expect}")
  endif()
endfunction()

set(c_args -std=c99 -Wall -Wextra -pedantic -Werror "${WORK}/use.c")
compile(matching_api OK "${C_COMPILER}" ${c_args} "-I${INCLUDE_DIR}")
set(version_error "probe_cal.h was exported for the probecal C API version 3; this probecal/core/c_api.h defines another PROBECAL_C_API_VERSION or none: export the calibration again")
compile(api_version_2 "${version_error}" "${C_COMPILER}" ${c_args}
        "-I${WORK}/fake2")
compile(api_version_1 "${version_error}" "${C_COMPILER}" ${c_args}
        "-I${WORK}/fake1")
compile(api_without_version "${version_error}" "${C_COMPILER}" ${c_args}
        "-I${WORK}/fake0")
math(EXPR fewer "${ORIENTATIONS} - 1")
compile(too_few_orientations "probe_cal.h holds ${ORIENTATIONS} head orientations; PROBECAL_C_MAX_ORIENTATIONS is smaller: build with -DPROBECAL_C_MAX_ORIENTATIONS=${ORIENTATIONS} or more"
        "${C_COMPILER}" ${c_args} "-I${INCLUDE_DIR}"
        -DPROBECAL_C_MAX_ORIENTATIONS=${fewer})
compile(enough_orientations OK "${C_COMPILER}" ${c_args} "-I${INCLUDE_DIR}"
        -DPROBECAL_C_MAX_ORIENTATIONS=${ORIENTATIONS})
compile(as_cxx "probe_cal.h is C99 [(]designated initialisers[)], not C[+][+]"
        "${CXX_COMPILER}" -x c++ "${WORK}/use.c" "-I${INCLUDE_DIR}")
message("the header's guards hold")
