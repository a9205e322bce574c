# Runs `probecal fit-sphere` on a NIST least-squares sphere reference pair
# (../shared/reference/nist-sphere, README there) and compares its JSON with
# the reference, in exact decimal arithmetic:
#
#   cmake -DPROGRAM=probecal -DNIST_DIR=dir -DNAME=sph5 -DOUT=dir
#         [-DRADIUS=mm] -P check_nist_sphere.cmake
#
# Free fit: centre and radius (the reference's diameter / 2) must agree within
# 2 * epsilon * (the largest |coordinate| of the points), epsilon = 2^-52:
# 2 ulps of the data's largest coordinate, 4.1e-13 mm for sph5 (coordinates
# ~930 mm), about 1e-15 mm for sph11 and sph14. That is what double arithmetic
# allows: reading the decimals moves the exact fit by under half such an ulp,
# the fit's own rounding and printing the result add about one more
# (tests/unit/sphere_fit_test.cc NistSphereTest measures the same).
# With RADIUS (the reference radius, given as a decimal): the fixed-radius fit
# at the optimum's radius has the optimum's centre; the same tolerance.
#
# Skips (prints "... not found ...: skipping", see SKIP_REGULAR_EXPRESSION)
# when the reference data are absent.
#
# CMake has integer arithmetic only (64-bit): numbers are parsed into fixed
# point at 1e-24 mm, held as four 9-digit chunks, and subtracted chunk-wise.

set(csv "${NIST_DIR}/${NAME}.csv")
set(ref "${NIST_DIR}/${NAME}.fit.json")
if(NOT EXISTS "${csv}" OR NOT EXISTS "${ref}")
  message("NIST reference pair ${NAME} not found in ${NIST_DIR}: skipping")
  return()
endif()

set(kFractionDigits 24)

# Parses a decimal number (optional sign, digits, optional fraction and
# exponent) into `out_var`: a list "sign;c3;c2;c1;c0" of the value in units of
# 1e-24, |value| = c3 c2 c1 c0 (9 digits a chunk, no leading zeros).
function(to_fixed text out_var)
  string(STRIP "${text}" text)
  if(NOT text MATCHES "^([-+]?)([0-9]*)\\.?([0-9]*)([eE]([-+]?[0-9]+))?$")
    message(FATAL_ERROR "not a decimal number: '${text}'")
  endif()
  set(sign 1)
  if(CMAKE_MATCH_1 STREQUAL "-")
    set(sign -1)
  endif()
  set(int_digits "${CMAKE_MATCH_2}")
  set(frac_digits "${CMAKE_MATCH_3}")
  set(exponent 0)
  if(NOT "${CMAKE_MATCH_5}" STREQUAL "")
    math(EXPR exponent "${CMAKE_MATCH_5}")
  endif()
  set(digits "${int_digits}${frac_digits}")
  string(LENGTH "${frac_digits}" frac_length)
  # value = digits * 10^(exponent - frac_length); in units of 1e-24:
  # digits * 10^(exponent - frac_length + 24).
  math(EXPR shift "${exponent} - ${frac_length} + ${kFractionDigits}")
  if(shift GREATER_EQUAL 0)
    string(REPEAT "0" ${shift} zeros)
    string(APPEND digits "${zeros}")
  else()
    math(EXPR cut "-(${shift})")
    string(LENGTH "${digits}" length)
    if(cut GREATER_EQUAL length)
      set(digits "0")
    else()
      math(EXPR keep "${length} - ${cut}")
      string(SUBSTRING "${digits}" 0 ${keep} digits)  # truncated: < 1e-24
    endif()
  endif()
  string(REGEX REPLACE "^0+" "" digits "${digits}")
  string(LENGTH "${digits}" length)
  if(length GREATER 36)
    message(FATAL_ERROR "number too large for the comparison: '${text}'")
  endif()
  math(EXPR pad "36 - ${length}")
  string(REPEAT "0" ${pad} zeros)
  set(digits "${zeros}${digits}")
  set(result ${sign})
  foreach(start 0 9 18 27)
    string(SUBSTRING "${digits}" ${start} 9 chunk)
    string(REGEX REPLACE "^0+" "" chunk "${chunk}")
    if(chunk STREQUAL "")
      set(chunk 0)
    endif()
    list(APPEND result ${chunk})
  endforeach()
  set(${out_var} "${result}" PARENT_SCOPE)
endfunction()

# a_scale * a - b in units of 1e-24 (a_scale 1 or 2) into `out_var`, or
# "overflow" when that exceeds ~9e-6 mm (no closer comparison is needed).
function(fixed_difference a a_scale b out_var)
  list(GET a 0 sa)
  list(GET b 0 sb)
  set(acc 0)
  foreach(k 1 2 3 4)
    list(GET a ${k} ca)
    list(GET b ${k} cb)
    if(acc GREATER 9000000000 OR acc LESS -9000000000)
      set(${out_var} overflow PARENT_SCOPE)
      return()
    endif()
    math(EXPR acc "${acc} * 1000000000 + ${a_scale} * ${sa} * ${ca} - ${sb} * ${cb}")
  endforeach()
  set(${out_var} ${acc} PARENT_SCOPE)
endfunction()

# `units` (an integer count of 1e-24 mm) as "d.ddde-XX" mm.
function(format_units units out_var)
  set(sign "")
  if(units LESS 0)
    set(sign "-")
    math(EXPR units "-(${units})")
  endif()
  if(units EQUAL 0)
    set(${out_var} "0" PARENT_SCOPE)
    return()
  endif()
  string(LENGTH "${units}" n)
  math(EXPR exponent "${n} - 1 - ${kFractionDigits}")
  string(SUBSTRING "${units}" 0 1 lead)
  string(SUBSTRING "${units}" 1 2 rest)
  set(${out_var} "${sign}${lead}.${rest}e${exponent}" PARENT_SCOPE)
endfunction()

# The tolerance, in units of 1e-24: 2 * 2^-52 * (largest |coordinate|).
file(STRINGS "${csv}" lines)
set(largest "")
foreach(line IN LISTS lines)
  if(line MATCHES "^[ \t]*(#|$)" OR line MATCHES "^[ \t]*[xXyYzZ][ \t]*,")
    continue()
  endif()
  string(REPLACE "," ";" fields "${line}")
  foreach(field IN LISTS fields)
    to_fixed("${field}" value)
    # Magnitude as a 36-digit string, comparable as text.
    list(SUBLIST value 1 4 chunks)
    set(magnitude "")
    foreach(chunk IN LISTS chunks)
      string(LENGTH "${chunk}" n)
      math(EXPR pad "9 - ${n}")
      string(REPEAT "0" ${pad} zeros)
      string(APPEND magnitude "${zeros}${chunk}")
    endforeach()
    if(largest STREQUAL "" OR magnitude STRGREATER largest)
      set(largest "${magnitude}")
    endif()
  endforeach()
endforeach()
# In units of 1e-6 mm (the first 18 of the 36 digits), then
# tol = largest_um * 1e18 * 2^-51 = largest_um * 444.0892 (1e-24 units).
string(SUBSTRING "${largest}" 0 18 largest_um)
string(REGEX REPLACE "^0+" "" largest_um "${largest_um}")
if(largest_um STREQUAL "")
  set(largest_um 0)
endif()
math(EXPR tolerance "${largest_um} * 4440892 / 10000")

# Run the fit.
set(out_json "${OUT}/${NAME}.fit.out.json")
file(REMOVE "${out_json}")
set(args fit-sphere "${csv}" --json "${out_json}")
if(DEFINED RADIUS)
  list(APPEND args --radius "${RADIUS}")
endif()
execute_process(COMMAND "${PROGRAM}" ${args}
  RESULT_VARIABLE code OUTPUT_VARIABLE stdout ERROR_VARIABLE stderr)
message("${stdout}${stderr}")
if(NOT code EQUAL 0)
  message(FATAL_ERROR "probecal fit-sphere exited ${code}")
endif()
file(READ "${out_json}" ours)
# Our numbers as the tool wrote them (CMake's JSON parser would reprint them
# through a double with 17 digits).
set(number "([-+0-9.eE]+)")
if(NOT ours MATCHES "\"center\": *\\[ *${number} *, *${number} *, *${number} *\\]")
  message(FATAL_ERROR "no center [3] in ${out_json}:\n${ours}")
endif()
set(our_center "${CMAKE_MATCH_1};${CMAKE_MATCH_2};${CMAKE_MATCH_3}")
if(NOT ours MATCHES "\"radius\": *${number}")
  message(FATAL_ERROR "no radius in ${out_json}:\n${ours}")
endif()
set(our_radius "${CMAKE_MATCH_1}")
file(READ "${ref}" theirs)

set(worst 0)
set(failed "")
foreach(k 0 1 2)
  list(GET our_center ${k} a)
  string(JSON b GET "${theirs}" center ${k})
  to_fixed("${a}" fa)
  to_fixed("${b}" fb)
  fixed_difference("${fa}" 1 "${fb}" d)
  if(d STREQUAL "overflow")
    message("center[${k}]  ours ${a}  NIST ${b}  differ by more than 9e-6 mm")
    list(APPEND failed "center[${k}]")
    continue()
  endif()
  if(d LESS 0)
    math(EXPR d "-(${d})")
  endif()
  format_units(${d} shown)
  message("center[${k}]  ours ${a}  NIST ${b}  |difference| ${shown} mm")
  if(d GREATER tolerance)
    list(APPEND failed "center[${k}]")
  endif()
  if(d GREATER worst)
    set(worst ${d})
  endif()
endforeach()
# Radius against the reference diameter: |2 r - D| <= 2 tolerance.
set(a "${our_radius}")
string(JSON b GET "${theirs}" diameter)
to_fixed("${a}" fa)
to_fixed("${b}" fb)
fixed_difference("${fa}" 2 "${fb}" d)
if(d STREQUAL "overflow")
  message("diameter   ours 2 * ${a}  NIST ${b}  differ by more than 9e-6 mm")
  list(APPEND failed radius)
else()
  if(d LESS 0)
    math(EXPR d "-(${d})")
  endif()
  math(EXPR d "${d} / 2")
  format_units(${d} shown)
  message("radius     ours ${a}  NIST ${b} / 2  |difference| ${shown} mm")
  if(d GREATER tolerance)
    list(APPEND failed radius)
  endif()
  if(d GREATER worst)
    set(worst ${d})
  endif()
endif()
string(JSON count GET "${ours}" count)

format_units(${worst} worst_shown)
format_units(${tolerance} tolerance_shown)
math(EXPR largest_mm "${largest_um} / 1000000")
message("${NAME}: ${count} points; largest difference ${worst_shown} mm, "
        "tolerance ${tolerance_shown} mm (2 eps * largest |coordinate|, "
        "~${largest_mm} mm)")
if(failed)
  message(FATAL_ERROR "${NAME}: ${failed} differ from the NIST reference by "
                      "more than the tolerance")
endif()
