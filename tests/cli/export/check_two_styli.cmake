# Two styli in one C file: exports CAL_A as STYLUS_A (double) and CAL_B as
# STYLUS_B (float, --force: it may be undetermined), compiles two_styli.c
# against both and the C API archive, and runs it.
#
#   cmake -DPROBECAL=exe -DC_COMPILER=cc -DINCLUDE_DIR=dir -DCORE_C=lib.a
#         -DC_SOURCE=two_styli.c -DCAL_A=a.json -DCAL_B=b.json -DWORK=dir
#         ["-DC_FLAGS=flags"] -P check_two_styli.cmake
cmake_minimum_required(VERSION 3.22)
separate_arguments(c_flags UNIX_COMMAND "${C_FLAGS}")
file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}")

function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE code
    OUTPUT_VARIABLE out ERROR_VARIABLE err)
  message("${out}${err}")
  if(NOT code EQUAL 0)
    string(REPLACE ";" " " command "${ARGN}")
    message(FATAL_ERROR "failed (${code}): ${command}")
  endif()
endfunction()

run("${PROBECAL}" export "${CAL_A}" --format c-header --name STYLUS_A
    -o "${WORK}/stylus_a.h")
run("${PROBECAL}" export "${CAL_B}" --format c-header --name STYLUS_B
    --precision float --force -o "${WORK}/stylus_b.h")
run("${C_COMPILER}" -std=c99 -Wall -Wextra -pedantic -Werror ${c_flags}
    "-I${INCLUDE_DIR}" "-I${WORK}" "${C_SOURCE}" "${CORE_C}" -lstdc++ -lm
    -o "${WORK}/two_styli")
run("${WORK}/two_styli")
