# The probecal tool end to end: exit codes and messages (label `cli`).
if(NOT TARGET probecal_cli)
  return()
endif()

# probecal_cli_test(NAME <name> CODE <exit code> ARGS <args...>
#                   [STDERR <regex>] [STDOUT <regex>] [NO_FILE <path>])
function(probecal_cli_test)
  cmake_parse_arguments(ARG "" "NAME;CODE;STDERR;STDOUT;NO_FILE" "ARGS" ${ARGN})
  set(defs -DEXPECT_CODE=${ARG_CODE})
  if(DEFINED ARG_STDERR)
    list(APPEND defs "-DEXPECT_STDERR=${ARG_STDERR}")
  endif()
  if(DEFINED ARG_STDOUT)
    list(APPEND defs "-DEXPECT_STDOUT=${ARG_STDOUT}")
  endif()
  if(DEFINED ARG_NO_FILE)
    list(APPEND defs "-DEXPECT_NO_FILE=${ARG_NO_FILE}")
  endif()
  # Arguments travel to the script joined by '|' (a list would be split).
  string(REPLACE ";" "|" args "${ARG_ARGS}")
  add_test(NAME cli.${ARG_NAME}
    COMMAND ${CMAKE_COMMAND} "-DPROGRAM=$<TARGET_FILE:probecal_cli>"
            "-DARGS=${args}" ${defs}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_exit.cmake)
  set_tests_properties(cli.${ARG_NAME} PROPERTIES LABELS cli)
endfunction()

set(data ${PROJECT_SOURCE_DIR}/data)
set(bad ${CMAKE_CURRENT_SOURCE_DIR}/bad)

probecal_cli_test(NAME help CODE 0 ARGS --help STDOUT "inspect")
probecal_cli_test(NAME no_subcommand CODE 2 ARGS "" STDERR "subcommand")
probecal_cli_test(NAME unknown_option CODE 2 ARGS inspect --frobnicate x.csv
  STDERR "frobnicate")
probecal_cli_test(NAME inspect_sample CODE 0 ARGS inspect ${data}/sample.csv
  STDOUT "points +624.*groups +10")
probecal_cli_test(NAME inspect_missing_file CODE 2
  ARGS inspect ${bad}/does_not_exist.csv STDERR "does_not_exist.csv")
probecal_cli_test(NAME inspect_bad_value CODE 2 ARGS inspect ${bad}/bad_value.csv
  STDERR "bad_value.csv:4:[0-9]+:")
probecal_cli_test(NAME inspect_missing_column CODE 2
  ARGS inspect ${bad}/missing_column.csv STDERR "missing_column.csv:1:.*pz")
probecal_cli_test(NAME inspect_binary CODE 2 ARGS inspect ${bad}/binary.csv
  STDERR "binary.csv:[0-9]+:[0-9]+:")
