# Checks a calibration JSON for the keys `probecal calibrate --json` documents
# (include/probecal/io/calibration_json.h), with CMake's own JSON parser.
file(READ "${JSON}" doc)
foreach(key model sphere_radius tip_radius sphere_center matrix axes offsets
            residuals std_dev determined undetermined outliers solver)
  string(JSON type ERROR_VARIABLE err TYPE "${doc}" ${key})
  if(err)
    message(FATAL_ERROR "missing key '${key}' in ${JSON}: ${err}")
  endif()
endforeach()
foreach(path "residuals;count" "residuals;rms" "residuals;max_abs"
             "residuals;form" "std_dev;tip_radius" "std_dev;sphere_center"
             "std_dev;matrix" "std_dev;offsets" "solver;name"
             "solver;iterations" "solver;evaluations" "solver;seconds"
             "solver;termination" "axes;x" "axes;y" "axes;z")
  string(JSON type ERROR_VARIABLE err TYPE "${doc}" ${path})
  if(err)
    message(FATAL_ERROR "missing key '${path}' in ${JSON}: ${err}")
  endif()
endforeach()
string(JSON rows LENGTH "${doc}" matrix)
string(JSON cols LENGTH "${doc}" matrix 0)
string(JSON determined GET "${doc}" determined)
string(JSON offset0 GET "${doc}" offsets 0 0)
if(NOT rows EQUAL 3 OR NOT cols EQUAL 3)
  message(FATAL_ERROR "matrix is not 3x3")
endif()
if(NOT determined STREQUAL "ON")
  message(FATAL_ERROR "the sample calibration should be determined: ${determined}")
endif()
if(NOT offset0 EQUAL 0)
  message(FATAL_ERROR "offsets[0] must be zero")
endif()
message("calibration JSON has every documented key")
