# The probecal tool end to end: exit codes and messages (label `cli`).
if(NOT TARGET probecal_cli)
  return()
endif()
# Build speed only: the asan preset's flags for the test tools (-O0).
separate_arguments(probecal_tool_flags UNIX_COMMAND "${PROBECAL_TEST_AND_APP_FLAGS}")
add_compile_options(${probecal_tool_flags})

# probecal_cli_test(NAME <name> CODE <exit code> ARGS <args...>
#                   [STDERR <regex>] [STDOUT <regex>] [NO_FILE <path>])
function(probecal_cli_test)
  cmake_parse_arguments(ARG "" "NAME;CODE;STDERR;STDOUT;NO_FILE" "ARGS" ${ARGN})
  set(defs -DEXPECT_CODE=${ARG_CODE})
  if(DEFINED ARG_STDERR)
    list(APPEND defs "-DEXPECT_STDERR=${ARG_STDERR}")
  endif()
  if(DEFINED ARG_STDOUT)
    list(APPEND defs "-DEXPECT_STDOUT=${ARG_STDOUT}")
  endif()
  if(DEFINED ARG_NO_FILE)
    list(APPEND defs "-DEXPECT_NO_FILE=${ARG_NO_FILE}")
  endif()
  # Arguments travel to the script joined by '|' (a list would be split).
  string(REPLACE ";" "|" args "${ARG_ARGS}")
  add_test(NAME cli.${ARG_NAME}
    COMMAND ${CMAKE_COMMAND} "-DPROGRAM=$<TARGET_FILE:probecal_cli>"
            "-DARGS=${args}" ${defs}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_exit.cmake)
  set_tests_properties(cli.${ARG_NAME} PROPERTIES LABELS cli)
endfunction()

set(data ${PROJECT_SOURCE_DIR}/data)
set(bad ${CMAKE_CURRENT_SOURCE_DIR}/bad)

probecal_cli_test(NAME help CODE 0 ARGS --help STDOUT "inspect")
probecal_cli_test(NAME no_subcommand CODE 2 ARGS "" STDERR "subcommand")
probecal_cli_test(NAME unknown_option CODE 2 ARGS inspect --frobnicate x.csv
  STDERR "frobnicate")
probecal_cli_test(NAME inspect_sample CODE 0 ARGS inspect ${data}/sample.csv
  STDOUT "points +626.*groups +10")
probecal_cli_test(NAME inspect_missing_file CODE 2
  ARGS inspect ${bad}/does_not_exist.csv STDERR "does_not_exist.csv")
probecal_cli_test(NAME inspect_bad_value CODE 2 ARGS inspect ${bad}/bad_value.csv
  STDERR "bad_value.csv:4:[0-9]+:")
probecal_cli_test(NAME inspect_missing_column CODE 2
  ARGS inspect ${bad}/missing_column.csv STDERR "missing_column.csv:1:.*pz")
probecal_cli_test(NAME inspect_binary CODE 2 ARGS inspect ${bad}/binary.csv
  STDERR "binary.csv:[0-9]+:[0-9]+:")

# --- calibrate ---------------------------------------------------------------
set(out ${CMAKE_CURRENT_BINARY_DIR})
add_executable(write_paper_data tools/write_paper_data.cc)
target_link_libraries(write_paper_data PRIVATE probecal::probecal)
add_test(NAME cli.fixture_paper_data
  COMMAND write_paper_data ${out})
set_tests_properties(cli.fixture_paper_data PROPERTIES
  LABELS cli FIXTURES_SETUP paper_data)

probecal_cli_test(NAME calibrate_sample CODE 0
  ARGS calibrate ${data}/sample.csv --sphere-radius 25 --json ${out}/sample_cal.json
  STDOUT "determined +yes")
probecal_cli_test(NAME calibrate_sample_threads CODE 0
  ARGS calibrate ${data}/sample.csv --sphere-radius 25 --threads 2
  STDOUT "tip radius")
probecal_cli_test(NAME calibrate_bad_threads CODE 2
  ARGS calibrate ${data}/sample.csv --sphere-radius 25 --threads 0
  STDERR "--threads")
probecal_cli_test(NAME calibrate_sample_strict CODE 0
  ARGS calibrate ${data}/sample.csv --sphere-radius 25 --strict)
probecal_cli_test(NAME calibrate_paper_noise CODE 0
  ARGS calibrate ${out}/paper_exp2_noise.csv --sphere-radius 25 --model paper5
       --tip-radius 5 --initial-matrix 1,0,0,0,1,0,0,0,1
  STDOUT "WARNING: [0-9]+ quantities are NOT DETERMINED.*axes")
probecal_cli_test(NAME calibrate_paper_noise_strict CODE 4
  ARGS calibrate ${out}/paper_exp2_noise.csv --sphere-radius 25 --strict
       --model rigid --json ${out}/strict.json
  STDERR "--strict")
# The linear model on single-depth radial data: gain and tip radius slide
# together (docs/physics.md P1) to a non-physical optimum; a failure, exit 3, and
# no JSON written.
probecal_cli_test(NAME calibrate_paper_noise_linear_fails CODE 3
  ARGS calibrate ${out}/paper_exp2_noise.csv --sphere-radius 25
       --json ${out}/failed.json
  STDERR "non-physical optimum" NO_FILE ${out}/failed.json)
set_tests_properties(cli.calibrate_paper_noise cli.calibrate_paper_noise_strict
  cli.calibrate_paper_noise_linear_fails
  PROPERTIES FIXTURES_REQUIRED paper_data)
probecal_cli_test(NAME calibrate_missing_radius CODE 2
  ARGS calibrate ${data}/sample.csv STDERR "sphere-radius")
probecal_cli_test(NAME calibrate_negative_radius CODE 2
  ARGS calibrate ${data}/sample.csv --sphere-radius -3 STDERR "sphere-radius")
probecal_cli_test(NAME calibrate_bad_model CODE 2
  ARGS calibrate ${data}/sample.csv --sphere-radius 25 --model cubic
  STDERR "model")
probecal_cli_test(NAME calibrate_bad_matrix CODE 2
  ARGS calibrate ${data}/sample.csv --sphere-radius 25 --initial-matrix 1,0,0,0,1
  STDERR "--initial-matrix: expected ',' after entry 5")
probecal_cli_test(NAME calibrate_bad_file CODE 2
  ARGS calibrate ${bad}/bad_value.csv --sphere-radius 25
  STDERR "bad_value.csv:4:5:")
probecal_cli_test(NAME calibrate_too_few_points CODE 2
  ARGS calibrate ${bad}/bad_value.csv --sphere-radius 25
  STDERR "bad_value.csv")
probecal_cli_test(NAME calibrate_json_unwritable CODE 2
  ARGS calibrate ${data}/sample.csv --sphere-radius 25
       --json ${out}/no_such_dir/cal.json
  STDERR "no_such_dir" NO_FILE ${out}/no_such_dir/cal.json)

# Files that cannot be a probe's scan (docs/plausibility.md), made from the
# sample at test time: in micrometres, and with s and p swapped. Refused as
# bad input naming the cause, no JSON written.
set(implausible ${out}/implausible)
add_test(NAME cli.fixture_implausible_data
  COMMAND ${CMAKE_COMMAND} -DIN=${data}/sample.csv -DOUT_DIR=${implausible}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/write_implausible_data.cmake)
set_tests_properties(cli.fixture_implausible_data PROPERTIES
  LABELS cli FIXTURES_SETUP implausible_data)
probecal_cli_test(NAME calibrate_micrometres CODE 2
  ARGS calibrate ${implausible}/micrometres.csv --sphere-radius 25
       --json ${implausible}/micrometres.json
  STDERR "micrometres.csv: the scale readings lie on a sphere of radius 27[0-9.]+ \\(R = 25 mm\\).*look like micrometres; convert the file to mm"
  NO_FILE ${implausible}/micrometres.json)
probecal_cli_test(NAME calibrate_swapped_columns CODE 2
  ARGS calibrate ${implausible}/swapped.csv --sphere-radius 25
       --json ${implausible}/swapped.json
  STDERR "swapped.csv: s and p may be swapped: the s cloud is not a sphere of radius R \\+ r"
  NO_FILE ${implausible}/swapped.json)
# A converged fit refused as non-physical (a simulated probe with gains
# 0.25: deflections not in mm): exit 3 with the reason, and not the solver's
# report, which explains solver failures.
probecal_cli_test(NAME simulate_quarter_gains CODE 0
  ARGS simulate -o ${implausible}/quarter_gains.csv
       --matrix 0.25,0,0,0,0.25,0,0,0,0.25 --depths 0.05,0.2)
set_tests_properties(cli.simulate_quarter_gains PROPERTIES
  FIXTURES_REQUIRED implausible_data FIXTURES_SETUP quarter_gains)
probecal_cli_test(NAME calibrate_gains_not_a_probe CODE 3
  ARGS calibrate ${implausible}/quarter_gains.csv --sphere-radius 25
       --json ${implausible}/quarter_gains.json
  STDERR "^probecal calibrate: [^\n]*quarter_gains.csv: the calibration is non-physical, not a probe's: the gain of probe axis X is 0.25, outside 0.5 to 2 [^\n]*\n$"
  NO_FILE ${implausible}/quarter_gains.json)
set_tests_properties(cli.calibrate_gains_not_a_probe PROPERTIES
  FIXTURES_REQUIRED quarter_gains)
set_tests_properties(cli.calibrate_micrometres cli.calibrate_swapped_columns
  PROPERTIES FIXTURES_REQUIRED implausible_data)

# The JSON a calibration writes has every documented key.
add_test(NAME cli.calibrate_json_keys
  COMMAND ${CMAKE_COMMAND} -DJSON=${out}/sample_cal.json
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_calibration_json.cmake)
set_tests_properties(cli.calibrate_json_keys PROPERTIES LABELS cli
  DEPENDS cli.calibrate_sample)

# The hybrid solver with the progressive driver, end to end.
probecal_cli_test(NAME calibrate_simplex_progressive CODE 0
  ARGS calibrate ${data}/sample.csv --sphere-radius 25 --model rigid
       --solver simplex-ga --progressive spread --json ${out}/sga.json
  STDOUT "simplex-ga.*progressive +spread, [0-9]+ stages")
probecal_cli_test(NAME calibrate_bad_solver CODE 2
  ARGS calibrate ${data}/sample.csv --sphere-radius 25 --solver newton
  STDERR "solver")
probecal_cli_test(NAME calibrate_simplex_with_loss CODE 2
  ARGS calibrate ${data}/sample.csv --sphere-radius 25 --solver simplex-ga
       --loss huber
  STDERR "robust loss is available with the ceres solver only")
# The noise, outlier and loss options.
probecal_cli_test(NAME calibrate_scale_noise_negative CODE 2
  ARGS calibrate ${data}/sample.csv --sphere-radius 25 --scale-noise -1
  STDERR "--scale-noise: expected a number >= 0, got -1")
probecal_cli_test(NAME calibrate_probe_noise_not_a_number CODE 2
  ARGS calibrate ${data}/sample.csv --sphere-radius 25 --probe-noise abc
  STDERR "--probe-noise: expected a number >= 0, got abc")
probecal_cli_test(NAME calibrate_probe_noise_infinite CODE 2
  ARGS calibrate ${data}/sample.csv --sphere-radius 25 --probe-noise inf
  STDERR "--probe-noise: expected a finite number")
probecal_cli_test(NAME calibrate_noise_both_zero CODE 2
  ARGS calibrate ${data}/sample.csv --sphere-radius 25 --scale-noise 0
       --probe-noise 0
  STDERR "--scale-noise and --probe-noise: at least one must be positive")
probecal_cli_test(NAME calibrate_loss_scale_zero CODE 2
  ARGS calibrate ${data}/sample.csv --sphere-radius 25 --loss huber
       --loss-scale 0
  STDERR "--loss-scale")
probecal_cli_test(NAME calibrate_huber_scale_from_data CODE 0
  ARGS calibrate ${data}/sample.csv --sphere-radius 25 --loss huber
  STDOUT "determined +yes")
probecal_cli_test(NAME calibrate_noise_given CODE 0
  ARGS calibrate ${data}/sample.csv --sphere-radius 25 --scale-noise 0.0001
       --probe-noise 0.0002 --json ${out}/noise_cal.json
  STDOUT "determined +yes")
add_test(NAME cli.calibrate_noise_json
  COMMAND ${CMAKE_COMMAND} -DJSON=${out}/noise_cal.json
          -DEXPECT_SCALE_NOISE=0.0001 -DEXPECT_PROBE_NOISE=0.0002
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_calibration_json.cmake)
set_tests_properties(cli.calibrate_noise_json PROPERTIES LABELS cli
  DEPENDS cli.calibrate_noise_given)
probecal_cli_test(NAME calibrate_help_names_the_new_options CODE 0
  ARGS calibrate --help
  STDOUT "--scale-noise.*--probe-noise.*--exclude-outliers.*model does not fit")

# One outlier of 30 um: its line in the file, in the JSON and the report; in
# a plain fit it inflates the residual sigma until the frame is undetermined,
# and the report says so rather than blame the plan.
add_test(NAME cli.fixture_outlier_data
  COMMAND ${CMAKE_COMMAND} -DIN=${data}/sample.csv
          -DOUT=${out}/sample_outlier.csv
          -P ${CMAKE_CURRENT_SOURCE_DIR}/write_outlier_dataset.cmake)
set_tests_properties(cli.fixture_outlier_data PROPERTIES LABELS cli
  FIXTURES_SETUP outlier_data)
probecal_cli_test(NAME calibrate_outlier CODE 0
  ARGS calibrate ${out}/sample_outlier.csv --sphere-radius 25
       --json ${out}/outlier_cal.json
  STDOUT "1 outlier \\(0.16%\\) inflates the residual sigma: use --loss huber or --exclude-outliers.*rms without outliers [0-9.]+ um\noutliers +1\n")
probecal_cli_test(NAME calibrate_outlier_excluded CODE 0
  ARGS calibrate ${out}/sample_outlier.csv --sphere-radius 25
       --exclude-outliers
  STDOUT "outliers +1\n")
set_tests_properties(cli.calibrate_outlier cli.calibrate_outlier_excluded
  PROPERTIES FIXTURES_REQUIRED outlier_data)
add_test(NAME cli.calibrate_outlier_json
  COMMAND ${CMAKE_COMMAND} -DJSON=${out}/outlier_cal.json
          -DEXPECT_OUTLIER_LINE=13
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_calibration_json.cmake)
set_tests_properties(cli.calibrate_outlier_json PROPERTIES LABELS cli
  DEPENDS cli.calibrate_outlier)

add_test(NAME cli.calibrate_json_stages
  COMMAND ${CMAKE_COMMAND} -DJSON=${out}/sga.json -DEXPECT_STAGES=ON
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_calibration_json.cmake)
set_tests_properties(cli.calibrate_json_stages PROPERTIES LABELS cli
  DEPENDS cli.calibrate_simplex_progressive)

# probecal simulate.
include(${CMAKE_CURRENT_SOURCE_DIR}/simulate_tests.cmake)
# probecal design.
include(${CMAKE_CURRENT_SOURCE_DIR}/design_tests.cmake)
# The orientation models, the quadratic model and --model auto.
include(${CMAKE_CURRENT_SOURCE_DIR}/calibrate_models_tests.cmake)

# probecal apply, export, report, fit-sphere.
include(${CMAKE_CURRENT_SOURCE_DIR}/apply_tests.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/export_tests.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/report_tests.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/fit_sphere_tests.cmake)

# Reliability: resource limits, interrupted writes.
include(${CMAKE_CURRENT_SOURCE_DIR}/limits_tests.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/interrupt_tests.cmake)
