# Checks a truth JSON for the keys `probecal simulate --truth` documents
# (include/probecal/io/truth_json.h), with CMake's own JSON parser.
#   cmake -DJSON=truth.json [-DEXPECT_SEED=n] [-DEXPECT_CONSISTENT=ON|OFF]
#         [-DEXPECT_QUADRATIC_00=q] -P check_truth_json.cmake
file(READ "${JSON}" doc)
foreach(path format sphere_radius tip_radius sphere_center matrix axes
             "axes;x" "axes;y" "axes;z" gains offsets plan errors
             format_version quadratic orientation_model orientations
             "orientations;0;matrix" "orientations;0;quadratic"
             "orientations;0;tip_radius" "orientations;0;offset"
             "plan;points_per_circle" "plan;great_circles"
             "plan;latitude_elevations_deg" "plan;depths_mm"
             "plan;friction_ratio" "plan;compliance_in_probe"
             "plan;stem_direction" "plan;stem_half_angle_deg"
             "errors;seed" "errors;path_sigma_mm" "errors;touch_sigma_mm"
             "errors;scale_noise_mm" "errors;probe_noise_mm"
             "errors;form_error_mm" "errors;lobing_amplitude_mm"
             "errors;lobing_order" "errors;exactly_consistent")
  string(JSON type ERROR_VARIABLE err TYPE "${doc}" ${path})
  if(err)
    message(FATAL_ERROR "missing key '${path}' in ${JSON}: ${err}")
  endif()
endforeach()
string(JSON format GET "${doc}" format)
string(JSON rows LENGTH "${doc}" matrix)
string(JSON cols LENGTH "${doc}" matrix 0)
string(JSON offset0 GET "${doc}" offsets 0 0)
if(NOT format STREQUAL "probecal-truth")
  message(FATAL_ERROR "format is '${format}', expected probecal-truth")
endif()
if(NOT rows EQUAL 3 OR NOT cols EQUAL 3)
  message(FATAL_ERROR "matrix is not 3x3")
endif()
if(NOT offset0 EQUAL 0)
  message(FATAL_ERROR "offsets[0] must be zero")
endif()
string(JSON format_version GET "${doc}" format_version)
string(JSON q_rows LENGTH "${doc}" quadratic)
string(JSON q_cols LENGTH "${doc}" quadratic 0)
if(NOT format_version EQUAL 2 OR NOT q_rows EQUAL 3 OR NOT q_cols EQUAL 6)
  message(FATAL_ERROR "format_version ${format_version} (expected 2) or "
                      "quadratic not 3x6")
endif()
if(DEFINED EXPECT_QUADRATIC_00)
  string(JSON q00 GET "${doc}" quadratic 0 0)
  if(NOT q00 STREQUAL "${EXPECT_QUADRATIC_00}")
    message(FATAL_ERROR "quadratic[0][0] is ${q00}, expected "
                        "${EXPECT_QUADRATIC_00}")
  endif()
endif()
if(DEFINED EXPECT_SEED)
  string(JSON seed GET "${doc}" errors seed)
  if(NOT seed STREQUAL "${EXPECT_SEED}")
    message(FATAL_ERROR "seed is ${seed}, expected ${EXPECT_SEED}")
  endif()
endif()
if(DEFINED EXPECT_CONSISTENT)
  string(JSON consistent GET "${doc}" errors exactly_consistent)
  if(NOT consistent STREQUAL "${EXPECT_CONSISTENT}")
    message(FATAL_ERROR
      "exactly_consistent is ${consistent}, expected ${EXPECT_CONSISTENT}")
  endif()
endif()
message("truth JSON has every documented key")
