# The Cortex-M4F firmware images (m4/): core-only build with the M4 toolchain
# at -Os, with -DNDEBUG (NDEBUG=ON) or without; then, per image, the symbol
# check, sizes and the worst-case stack of the surface point call chain, each
# bounded. With HARNESS_OUT, also runs the harness under qemu-arm (into
# HARNESS_OUT) and counts instructions per surface point call.
#   cmake -DSOURCE_DIR= -DWORK= -DHEADER_DIR= -DNDEBUG=ON|OFF
#         [-DHARNESS_OUT=] -P m4_image.cmake
include(${CMAKE_CURRENT_LIST_DIR}/sub_build.cmake)

# Bounds: the value measured with GCC 12.2 (Debian 12) plus a margin of 5 to
# 7 %, so that a compiler update passes and a new dependency (the assert
# path, __assert_func with fiprintf and malloc, adds about 8 KB) fails. The float image includes the precise (mixed) path, whose double
# additions bring libgcc's software double. The stack bounds are for the C
# API's own frames (see stack_of below).
set(text_bound_firmware_f 14716)
set(text_bound_firmware_d 27436)
set(stack_bound_probecal_surface_point_f 1130)
set(stack_bound_probecal_surface_point_mixed 700)
set(stack_bound_probecal_surface_point 1750)

# What a firmware image must not contain: the heap, C++ runtime support,
# stdio, assert and abort, exception unwinding.
set(forbidden_symbols
  "malloc|free|realloc|calloc|_malloc_r|_free_r|_realloc_r|_calloc_r"
  "_Znwj|_Znaj|_ZdlPv|_ZdaPv|_ZdlPvj|_ZdaPvj|_ZnwjRKSt9nothrow_t"
  "__cxa_[a-z_]+|__gxx_personality_v0|_Unwind_[A-Za-z_]+|__aeabi_unwind_cpp_pr[0-9]"
  "printf|fprintf|sprintf|snprintf|vprintf|vfprintf|fiprintf|iprintf|siprintf"
  "_printf_r|_vfprintf_r|_svfprintf_r|_vfiprintf_r|_fiprintf_r|puts|fputs|fwrite|_write"
  "__assert_func|__assert|abort|_exit|exit")
list(JOIN forbidden_symbols "|" forbidden)

if(NDEBUG)
  set(variant ndebug)
  set(opt "-Os -DNDEBUG")
else()
  set(variant assert)
  set(opt "-Os")
endif()
set(build ${WORK}/${variant})
set(targets firmware_f firmware_d)
if(HARNESS_OUT)
  set(targets all)
endif()
set(flags "-ffunction-sections -fdata-sections -fstack-usage -fcallgraph-info=su")
# Without ccache: it restores a cached object but not the -fcallgraph-info
# file beside it, and the stack bound needs that file.
sub_build(SOURCE ${SOURCE_DIR}/tests/firmware/m4 BUILD ${build}
  ARGS -DCMAKE_TOOLCHAIN_FILE=${SOURCE_DIR}/cmake/toolchains/arm-none-eabi-cortex-m4f.cmake
       -DPROBECAL_USE_CCACHE=OFF
       -DCMAKE_BUILD_TYPE=MinSizeRel
       "-DCMAKE_C_FLAGS_MINSIZEREL=${opt}" "-DCMAKE_CXX_FLAGS_MINSIZEREL=${opt}"
       "-DFIRMWARE_COMPILE_OPTIONS=${flags}"
       -DPROBECAL_SOURCE_DIR=${SOURCE_DIR} -DFIRMWARE_HEADER_DIR=${HEADER_DIR}
  TARGETS ${targets})

set(failures)

# The worst-case stack of FUNCTION: its frame plus the deepest chain of its
# callees in GCC's call graph (-fcallgraph-info=su) of the C API. Functions
# outside it (libgcc's soft-float and libm's sqrt) have no size there and
# count 0: stated, not hidden (they are listed).
file(GLOB_RECURSE ci_files ${build}/probecal/*.ci)
set(ci_text)
foreach(ci IN LISTS ci_files)
  file(READ ${ci} text)
  string(APPEND ci_text "${text}")
endforeach()
string(REGEX MATCHALL "node: { title: \"[^\"]+\" label: \"[^\"]*\"" nodes "${ci_text}")
string(REGEX MATCHALL "edge: { sourcename: \"[^\"]+\" targetname: \"[^\"]+\"" edges "${ci_text}")
set(uncounted)
foreach(node IN LISTS nodes)
  string(REGEX MATCH "title: \"([^\"]+)\"" _ "${node}")
  set(title "${CMAKE_MATCH_1}")
  string(MAKE_C_IDENTIFIER "${title}" id)
  if(node MATCHES "\\\\n([0-9]+) bytes \\(static\\)")
    set(frame_${id} ${CMAKE_MATCH_1})
  elseif(node MATCHES "bytes")
    list(APPEND failures "not a static frame: ${node}")
  else()
    set(frame_${id} 0)
  endif()
endforeach()
foreach(edge IN LISTS edges)
  string(REGEX MATCH "sourcename: \"([^\"]+)\" targetname: \"([^\"]+)\"" _ "${edge}")
  string(MAKE_C_IDENTIFIER "${CMAKE_MATCH_1}" from)
  list(APPEND callees_${from} "${CMAKE_MATCH_2}")
endforeach()
function(stack_of title out)
  string(MAKE_C_IDENTIFIER "${title}" id)
  set(deepest 0)
  set(chain)
  foreach(callee IN LISTS callees_${id})
    stack_of("${callee}" depth)
    if(depth GREATER deepest)
      set(deepest ${depth})
    endif()
    string(MAKE_C_IDENTIFIER "${callee}" callee_id)
    if(NOT DEFINED frame_${callee_id} OR
       (frame_${callee_id} EQUAL 0 AND NOT callee MATCHES "c_api"))
      list(APPEND uncounted ${callee})
    endif()
  endforeach()
  set(uncounted ${uncounted} PARENT_SCOPE)
  set(frame 0)
  if(DEFINED frame_${id})
    set(frame ${frame_${id}})
  endif()
  math(EXPR total "${frame} + ${deepest}")
  set(${out} ${total} PARENT_SCOPE)
endfunction()

foreach(function probecal_surface_point_f probecal_surface_point_mixed
                 probecal_surface_point)
  set(title)
  foreach(node IN LISTS nodes)
    if(node MATCHES "title: \"(([^\"]+:)?${function})\"")
      set(title "${CMAKE_MATCH_1}")
    endif()
  endforeach()
  if(NOT title)
    list(APPEND failures "${function}: not in the call graph")
    continue()
  endif()
  set(uncounted)
  stack_of("${title}" stack)
  list(REMOVE_DUPLICATES uncounted)
  list(JOIN uncounted " " uncounted)
  message(STATUS "${variant}: worst-case stack of ${function}: ${stack} B "
                 "(bound ${stack_bound_${function}}; not counted: ${uncounted})")
  if(stack GREATER stack_bound_${function})
    list(APPEND failures "${function}: stack ${stack} B > ${stack_bound_${function}} B")
  endif()
endforeach()

foreach(image firmware_f firmware_d)
  set(elf ${build}/${image}.elf)
  execute_process(COMMAND arm-none-eabi-nm ${elf} OUTPUT_VARIABLE nm
                  RESULT_VARIABLE rc)
  string(REPLACE "\n" ";" nm "${nm}")
  foreach(line IN LISTS nm)
    if(line MATCHES "^[0-9a-f ]+ [A-Za-z] (${forbidden})$")
      list(APPEND failures "${image}: forbidden symbol ${CMAKE_MATCH_1}")
    endif()
  endforeach()
  execute_process(COMMAND arm-none-eabi-size -A ${elf} OUTPUT_VARIABLE sections)
  foreach(section .ARM.extab .init_array)
    string(REPLACE "." "\\." pattern "${section}")
    if(sections MATCHES "\n${pattern} +([0-9]+)" AND NOT CMAKE_MATCH_1 EQUAL 0)
      list(APPEND failures "${image}: ${section} has ${CMAKE_MATCH_1} bytes")
    endif()
  endforeach()
  execute_process(COMMAND arm-none-eabi-size ${elf} OUTPUT_VARIABLE size)
  string(REGEX MATCH "\n *([0-9]+)[ \t]+([0-9]+)[ \t]+([0-9]+)" _ "${size}")
  set(text ${CMAKE_MATCH_1})
  message(STATUS "${variant}: ${image}.elf text ${text} data ${CMAKE_MATCH_2} "
                 "bss ${CMAKE_MATCH_3} B (text bound ${text_bound_${image}})")
  if(NOT text OR text GREATER text_bound_${image})
    list(APPEND failures "${image}: text ${text} B > ${text_bound_${image}} B")
  endif()
endforeach()

if(HARNESS_OUT)
  run_to_file(OUT ${HARNESS_OUT} COMMAND qemu-arm ${build}/harness_m4.elf)
  # Instructions executed per call: (11 calls - 1 call) / 10, counted one
  # instruction per translation block (-singlestep, unchained).
  foreach(precision f d)
    foreach(calls 1 11)
      set(log ${build}/count_${precision}_${calls}.log)
      execute_process(COMMAND qemu-arm -singlestep -d exec,nochain -D ${log}
                              ${build}/count_${precision}_${calls}.elf
                      RESULT_VARIABLE rc)
      file(STRINGS ${log} trace REGEX "^Trace")
      list(LENGTH trace count_${calls})
      file(REMOVE ${log})
      if(NOT rc EQUAL 0)
        list(APPEND failures "count_${precision}_${calls}: status ${rc}")
      endif()
    endforeach()
    math(EXPR per_call "(${count_11} - ${count_1}) / 10")
    message(STATUS "${variant}: ${per_call} instructions per surface point "
                   "call (${precision}, qemu-arm)")
  endforeach()
endif()

if(failures)
  list(JOIN failures "\n  " failures)
  message(FATAL_ERROR "firmware image (${variant}):\n  ${failures}")
endif()
message(STATUS "firmware image (${variant}): no forbidden symbols, sizes and stack within bounds")
