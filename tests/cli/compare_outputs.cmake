# Compares two files that must both exist: identical or different.
#   cmake -DA=file -DB=file -DEXPECT=same|different -P compare_outputs.cmake
foreach(f "${A}" "${B}")
  if(NOT EXISTS "${f}")
    message(FATAL_ERROR "missing ${f}")
  endif()
endforeach()
execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files "${A}" "${B}"
  RESULT_VARIABLE differ)
if(EXPECT STREQUAL "same" AND differ)
  message(FATAL_ERROR "${A} and ${B} differ")
elseif(EXPECT STREQUAL "different" AND NOT differ)
  message(FATAL_ERROR "${A} and ${B} are identical")
endif()
message("${A} and ${B}: ${EXPECT}, as expected")
