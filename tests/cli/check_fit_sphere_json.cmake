# Checks the JSON of `probecal fit-sphere --json` against expected values:
#   cmake -DJSON=file -DEXPECT_CENTER="x;y;z" -DEXPECT_RADIUS=r
#         -DEXPECT_COUNT=n -DEXPECT_FIXED=ON|OFF -P check_fit_sphere_json.cmake
# Keys center [3], radius, rms, count (and radius_fixed, max_abs,
# iterations); the values must equal the expected decimals exactly (use data
# whose fit is exact in binary, e.g. integer coordinates on a sphere).
file(READ "${JSON}" doc)
string(JSON n LENGTH "${doc}" center)
if(NOT n EQUAL 3)
  message(FATAL_ERROR "center has ${n} entries, expected 3")
endif()
foreach(key radius rms count radius_fixed max_abs iterations)
  string(JSON type ERROR_VARIABLE err TYPE "${doc}" ${key})
  if(err)
    message(FATAL_ERROR "missing key '${key}' in ${JSON}: ${err}")
  endif()
endforeach()
foreach(k 0 1 2)
  string(JSON v GET "${doc}" center ${k})
  list(GET EXPECT_CENTER ${k} e)
  if(NOT v EQUAL e)
    message(FATAL_ERROR "center[${k}] = ${v}, expected ${e}")
  endif()
endforeach()
string(JSON radius GET "${doc}" radius)
string(JSON count GET "${doc}" count)
string(JSON fixed GET "${doc}" radius_fixed)
if(NOT radius EQUAL EXPECT_RADIUS OR NOT count EQUAL EXPECT_COUNT)
  message(FATAL_ERROR "radius ${radius}, count ${count}: expected "
                      "${EXPECT_RADIUS}, ${EXPECT_COUNT}")
endif()
if((EXPECT_FIXED AND NOT fixed) OR (NOT EXPECT_FIXED AND fixed))
  message(FATAL_ERROR "radius_fixed is ${fixed}, expected ${EXPECT_FIXED}")
endif()
message("${JSON}: center ${EXPECT_CENTER}, radius ${radius}, count ${count}")
