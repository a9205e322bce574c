# A firmware build, end to end: export a calibration as a C header, compile a
# C file against it and the C API archive, and check points against
# `probecal apply` on the same readings.
#
#   cmake -DPROBECAL=exe -DC_COMPILER=cc -DINCLUDE_DIR=dir -DCORE_C=lib.a
#         -DC_SOURCE=check_point.c -DCAL=cal.json -DDATA=readings.csv
#         -DWORK=dir [-DSTRIDE=n] [-DMIN_DEFLECTION=mm] ["-DC_FLAGS=flags"]
#         [-DPRECISION=double|float] ["-DEXPORT_ARGS=--force"]
#         -P check_c_export.cmake
#
# Every STRIDE-th row of DATA is checked (default every row). PRECISION
# float exports with --precision float and builds C_SOURCE with
# -DCHECK_FLOAT (the C API's float functions).
cmake_minimum_required(VERSION 3.22)  # List commands keep empty elements.
if(NOT DEFINED STRIDE)
  set(STRIDE 1)
endif()
if(NOT DEFINED MIN_DEFLECTION)
  set(MIN_DEFLECTION 0.001)
endif()
if(NOT DEFINED PRECISION)
  set(PRECISION double)
endif()
separate_arguments(c_flags UNIX_COMMAND "${C_FLAGS}")
separate_arguments(export_args UNIX_COMMAND "${EXPORT_ARGS}")
if(PRECISION STREQUAL "float")
  list(APPEND c_flags -DCHECK_FLOAT)
endif()
file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}")

function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE code
    OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT code EQUAL 0)
    string(REPLACE ";" " " command "${ARGN}")
    message(FATAL_ERROR "failed (${code}): ${command}\n${out}${err}")
  endif()
endfunction()

run("${PROBECAL}" export "${CAL}" --format c-header --precision ${PRECISION}
    ${export_args} -o "${WORK}/probe_cal.h")
run("${PROBECAL}" apply "${CAL}" "${DATA}" -o "${WORK}/applied.csv" --surface
    --min-deflection ${MIN_DEFLECTION})
run("${C_COMPILER}" -std=c99 -Wall -Wextra -pedantic -Werror ${c_flags}
    "-I${INCLUDE_DIR}" "-I${WORK}" "${C_SOURCE}" "${CORE_C}" -lstdc++ -lm
    -o "${WORK}/check_point")

file(STRINGS "${WORK}/applied.csv" lines)
list(POP_FRONT lines header)
string(REPLACE "," ";" names "${header}")
foreach(name sx sy sz px py pz x y z qx qy qz orientation)
  list(FIND names ${name} index_${name})
endforeach()
set(checked 0)
set(row 0)
foreach(line IN LISTS lines)
  math(EXPR keep "${row} % ${STRIDE}")
  math(EXPR row "${row} + 1")
  if(NOT keep EQUAL 0)
    continue()
  endif()
  # Empty fields (apply's empty q) survive as empty list elements.
  string(REPLACE "," ";" fields "${line}")
  set(args)
  if(index_orientation EQUAL -1)
    list(APPEND args 0)
  else()
    list(GET fields ${index_orientation} value)
    list(APPEND args ${value})
  endif()
  foreach(name sx sy sz px py pz)
    list(GET fields ${index_${name}} value)
    list(APPEND args ${value})
  endforeach()
  list(APPEND args ${MIN_DEFLECTION})
  foreach(name x y z qx qy qz)
    list(GET fields ${index_${name}} value)
    if(value STREQUAL "")
      set(value none)
    endif()
    list(APPEND args ${value})
  endforeach()
  execute_process(COMMAND "${WORK}/check_point" ${args}
    RESULT_VARIABLE code OUTPUT_VARIABLE out ERROR_VARIABLE err)
  message("row ${row}: ${out}${err}")
  if(NOT code EQUAL 0)
    message(FATAL_ERROR "row ${row} of ${DATA}: the C API and apply disagree")
  endif()
  math(EXPR checked "${checked} + 1")
endforeach()
if(checked EQUAL 0)
  message(FATAL_ERROR "no rows checked in ${DATA}")
endif()
message("${checked} points: the C API with the exported header agrees with apply")
