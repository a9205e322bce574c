# The harness (harness.c) on a hosted target, linked to probecal::core_c:
# included by tests/firmware/CMakeLists.txt (the host) and core_tests.cmake
# (the core-only sub-builds for x86-64-v3 and aarch64).
add_executable(firmware_harness ${CMAKE_CURRENT_LIST_DIR}/harness.c
                                ${CMAKE_CURRENT_LIST_DIR}/host_main.c)
target_link_libraries(firmware_harness PRIVATE probecal::core_c)
set_target_properties(firmware_harness PROPERTIES C_STANDARD 99
  C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
