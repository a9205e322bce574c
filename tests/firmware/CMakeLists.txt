# The `firmware` label: the core-only build cross-compiled and run.
#   firmware.m4_image_{ndebug,assert}  Cortex-M4F images (m4/), symbols,
#                                      sizes and stack bounded
#                                      (m4_image.cmake); the ndebug build also
#                                      runs the harness under qemu-arm and
#                                      counts instructions per call
#   firmware.aarch64_core_tests        the core's unit tests and the harness,
#                                      aarch64, under qemu-aarch64
#   firmware.x86_64_v3_core_tests      the same with -march=x86-64-v3 (FMA,
#                                      the generic path: no SSE2 kernels)
#   firmware.cross_target_agreement    the harness's outputs of the host,
#                                      x86-64-v3, aarch64 and the M4 agree
#                                      (compare_targets.cmake)
# Sub-builds go to this directory; they need arm-none-eabi-gcc (with
# newlib-nano), aarch64-linux-gnu-g++ and qemu-user (scripts/setup).
set(_work ${CMAKE_CURRENT_BINARY_DIR})
set(_toolchains ${PROJECT_SOURCE_DIR}/cmake/toolchains)

# The headers the M4 images include, exported by the tool from a calibration:
# float for the float hardware, double for the double API. The calibration
# has every field of the version 3 struct in use: a five-tip star stylus,
# each tip its own frame, tip radius, offset and Q (`probecal calibrate` of
# the studies' star scan with --orientations tip --model quadratic; its Q
# entries are known to a few um each, so it is not determined: --force).
file(MAKE_DIRECTORY ${_work}/header)
set(_calibration ${CMAKE_CURRENT_SOURCE_DIR}/star_quadratic_cal.json)
add_test(NAME firmware.export_header
  COMMAND probecal_cli export ${_calibration} --force
          --format c-header --name PROBE_CAL -o ${_work}/header/probe_cal.h)
add_test(NAME firmware.export_header_float
  COMMAND probecal_cli export ${_calibration} --force
          --format c-header --precision float --name PROBE_CAL_F
          -o ${_work}/header/probe_cal_f.h)
set_tests_properties(firmware.export_header firmware.export_header_float
  PROPERTIES LABELS firmware FIXTURES_SETUP firmware_header)

foreach(_ndebug ON OFF)
  if(_ndebug)
    set(_name firmware.m4_image_ndebug)
    set(_harness -DHARNESS_OUT=${_work}/harness_m4.txt)
  else()
    set(_name firmware.m4_image_assert)
    set(_harness)
  endif()
  add_test(NAME ${_name}
    COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
            -DWORK=${_work}/m4 -DHEADER_DIR=${_work}/header
            -DNDEBUG=${_ndebug} ${_harness}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/m4_image.cmake)
  set_tests_properties(${_name} PROPERTIES LABELS firmware TIMEOUT 600
    FIXTURES_REQUIRED firmware_header)
endforeach()
set_tests_properties(firmware.m4_image_ndebug PROPERTIES
  FIXTURES_SETUP firmware_outputs)

add_test(NAME firmware.aarch64_core_tests
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DBUILD=${_work}/aarch64
          -DTOOLCHAIN=${_toolchains}/aarch64-linux-gnu.cmake
          -DGTEST_SOURCE=/usr/src/googletest
          "-DEMULATOR=qemu-aarch64 -L /usr/aarch64-linux-gnu"
          -DHARNESS_OUT=${_work}/harness_aarch64.txt
          -P ${CMAKE_CURRENT_SOURCE_DIR}/core_cross.cmake)
add_test(NAME firmware.x86_64_v3_core_tests
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DBUILD=${_work}/x86-64-v3 -DFLAGS=-march=x86-64-v3
          -DHARNESS_OUT=${_work}/harness_x86-64-v3.txt
          -P ${CMAKE_CURRENT_SOURCE_DIR}/core_cross.cmake)
set_tests_properties(firmware.aarch64_core_tests firmware.x86_64_v3_core_tests
  PROPERTIES LABELS firmware TIMEOUT 600 FIXTURES_SETUP firmware_outputs)

# The harness on this host, built with the project.
include(harness/harness.cmake)
add_test(NAME firmware.host_harness
  COMMAND ${CMAKE_COMMAND} -DOUT=${_work}/harness_host.txt
          -DCOMMAND=$<TARGET_FILE:firmware_harness>
          -P ${CMAKE_CURRENT_SOURCE_DIR}/run_harness.cmake)
set_tests_properties(firmware.host_harness PROPERTIES LABELS firmware
  FIXTURES_SETUP firmware_outputs)

add_test(NAME firmware.cross_target_agreement
  COMMAND ${CMAKE_COMMAND}
          "-DFILES=${_work}/harness_host.txt;${_work}/harness_x86-64-v3.txt;${_work}/harness_aarch64.txt;${_work}/harness_m4.txt"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/compare_targets.cmake)
set_tests_properties(firmware.cross_target_agreement PROPERTIES
  LABELS firmware FIXTURES_REQUIRED firmware_outputs)
