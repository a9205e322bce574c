# The Cortex-M4F firmware image and the harness for qemu-arm, on the
# core-only build of probecal (add_subdirectory, as a firmware project would
# use it). Configured by m4_image.cmake with
# cmake/toolchains/arm-none-eabi-cortex-m4f.cmake;
# PROBECAL_SOURCE_DIR is the project, FIRMWARE_HEADER_DIR holds probe_cal.h
# and probe_cal_f.h,
# FIRMWARE_COMPILE_OPTIONS (a command line) are added to every compilation,
# probecal's too.
cmake_minimum_required(VERSION 3.22)
project(probecal_m4_firmware LANGUAGES C CXX)

set(PROBECAL_CORE_ONLY ON CACHE BOOL "" FORCE)
set(PROBECAL_BUILD_TESTS OFF CACHE BOOL "" FORCE)
set(PROBECAL_INSTALL OFF CACHE BOOL "" FORCE)
separate_arguments(_options UNIX_COMMAND "${FIRMWARE_COMPILE_OPTIONS}")
add_compile_options(${_options})
add_subdirectory(${PROBECAL_SOURCE_DIR} probecal)

set(CMAKE_C_STANDARD 99)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)

# Two images: float calls only, and double and float.
foreach(_image firmware_f firmware_d)
  add_executable(${_image} firmware.c startup.c)
  target_include_directories(${_image} PRIVATE ${FIRMWARE_HEADER_DIR})
  target_link_libraries(${_image} PRIVATE probecal::core_c m)
  target_link_options(${_image} PRIVATE -nostartfiles --specs=nosys.specs
    -T${CMAKE_CURRENT_SOURCE_DIR}/cortex_m4.ld -Wl,--gc-sections)
  set_target_properties(${_image} PROPERTIES SUFFIX .elf LINKER_LANGUAGE C)
endforeach()
target_compile_definitions(firmware_f PRIVATE FIRMWARE_FLOAT_ONLY)

# The harness on the M4's instruction set, as a Linux EABI program.
add_executable(harness_m4 ../harness/harness.c linux_start.c)
target_link_libraries(harness_m4 PRIVATE probecal::core_c m)
target_link_options(harness_m4 PRIVATE -nostartfiles --specs=nosys.specs)
set_target_properties(harness_m4 PROPERTIES SUFFIX .elf LINKER_LANGUAGE C)

# Instruction counts: 1 and 11 calls of the float and the double surface
# point (count_main.c).
foreach(_precision f d)
  foreach(_calls 1 11)
    set(_count count_${_precision}_${_calls})
    add_executable(${_count} count_main.c linux_start.c)
    target_compile_definitions(${_count} PRIVATE CALLS=${_calls}
      $<$<STREQUAL:${_precision},d>:COUNT_DOUBLE>)
    target_link_libraries(${_count} PRIVATE probecal::core_c m)
    target_link_options(${_count} PRIVATE -nostartfiles --specs=nosys.specs)
    set_target_properties(${_count} PROPERTIES SUFFIX .elf LINKER_LANGUAGE C)
  endforeach()
endforeach()
