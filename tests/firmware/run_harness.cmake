# Runs COMMAND (the host's harness), its output to OUT.
#   cmake -DCOMMAND= -DOUT= -P run_harness.cmake
include(${CMAKE_CURRENT_LIST_DIR}/sub_build.cmake)
run_to_file(OUT ${OUT} COMMAND ${COMMAND})
