# sub_build(SOURCE <dir> BUILD <dir> [ARGS <configure args...>]
#           [TARGETS <targets...>]): configures (once) and builds a project
# with the host's cmake, failing the calling test with the tail of the log.
# Included by the firmware label's cmake -P scripts.
function(sub_build)
  cmake_parse_arguments(ARG "" "SOURCE;BUILD" "ARGS;TARGETS" ${ARGN})
  if(NOT EXISTS "${ARG_BUILD}/CMakeCache.txt")
    execute_process(
      COMMAND ${CMAKE_COMMAND} -S ${ARG_SOURCE} -B ${ARG_BUILD} -G Ninja
              ${ARG_ARGS}
      RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
    if(NOT rc EQUAL 0)
      file(REMOVE "${ARG_BUILD}/CMakeCache.txt")
      message(FATAL_ERROR "configuring ${ARG_SOURCE} in ${ARG_BUILD} failed:\n${out}")
    endif()
  endif()
  set(targets)
  if(ARG_TARGETS)
    set(targets --target ${ARG_TARGETS})
  endif()
  execute_process(COMMAND ${CMAKE_COMMAND} --build ${ARG_BUILD} ${targets}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "building in ${ARG_BUILD} failed:\n${out}")
  endif()
endfunction()

# run_to_file(OUT <file> COMMAND <command...>): runs a program, its standard
# output to OUT; fails on a non-zero exit.
function(run_to_file)
  cmake_parse_arguments(ARG "" "OUT" "COMMAND" ${ARGN})
  execute_process(COMMAND ${ARG_COMMAND} OUTPUT_FILE ${ARG_OUT}
                  RESULT_VARIABLE rc ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${ARG_COMMAND} exited with ${rc}: ${err}")
  endif()
endfunction()
