# --- report and calibrate --report ---------------------------------------------
# Included by tests/cli/CMakeLists.txt: probecal_cli_test, ${data}, ${bad} and
# ${out} are defined there. Outputs go to ${out}/report, emptied first, so that
# a file left by an earlier run can neither satisfy nor fail a test.
set(rep ${out}/report)
add_test(NAME cli.report_fresh_dir
  COMMAND ${CMAKE_COMMAND} -DDIR=${rep}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/fresh_dir.cmake)
set_tests_properties(cli.report_fresh_dir PROPERTIES
  LABELS cli FIXTURES_SETUP report_dir)

# probecal_report_requires(<test> <fixture>...): needs their files (in ${rep});
# probecal_report_provides(<test> <fixture>): writes them.
function(probecal_report_requires test)
  set_tests_properties(cli.${test} PROPERTIES
    FIXTURES_REQUIRED "report_dir;${ARGN}")
endfunction()
function(probecal_report_provides test fixture)
  set_tests_properties(cli.${test} PROPERTIES
    FIXTURES_SETUP ${fixture} FIXTURES_REQUIRED report_dir)
endfunction()
# probecal_svg_check(NAME <name> SVG <file> TRACES <n> [UNDETERMINED ON|OFF]
#                    REQUIRES <fixture>)
function(probecal_svg_check)
  cmake_parse_arguments(ARG "" "NAME;SVG;TRACES;UNDETERMINED;REQUIRES" "" ${ARGN})
  set(defs -DSVG=${ARG_SVG} -DEXPECT_TRACES=${ARG_TRACES})
  if(DEFINED ARG_UNDETERMINED)
    list(APPEND defs -DEXPECT_UNDETERMINED=${ARG_UNDETERMINED})
  endif()
  add_test(NAME cli.${ARG_NAME}
    COMMAND ${CMAKE_COMMAND} ${defs}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/check_svg_report.cmake)
  set_tests_properties(cli.${ARG_NAME} PROPERTIES LABELS cli
    FIXTURES_REQUIRED ${ARG_REQUIRES})
endfunction()

probecal_cli_test(NAME report_help CODE 0 ARGS report --help
  STDOUT "CAL.json.*DATA.csv.*--output.*Examples:.*Exit codes")

# calibrate --report beside --json, then report from that JSON: both SVGs
# whole, self-contained, one trace for each of the sample's 10 groups.
probecal_cli_test(NAME calibrate_report CODE 0
  ARGS calibrate ${data}/sample.csv --sphere-radius 25 --json ${rep}/cal.json
       --report ${rep}/calibrate.svg
  STDOUT "determined +yes")
probecal_report_provides(calibrate_report report_cal)
probecal_svg_check(NAME calibrate_report_svg SVG ${rep}/calibrate.svg
  TRACES 10 UNDETERMINED OFF REQUIRES report_cal)

probecal_cli_test(NAME report_sample CODE 0
  ARGS report ${rep}/cal.json ${data}/sample.csv -o ${rep}/sample.svg
  STDOUT "sample.svg: [0-9]+ points of .*sample.csv, rms [0-9.]+ um")
probecal_report_requires(report_sample report_cal)
set_tests_properties(cli.report_sample PROPERTIES FIXTURES_SETUP report_sample)
probecal_svg_check(NAME report_sample_svg SVG ${rep}/sample.svg
  TRACES 10 UNDETERMINED OFF REQUIRES report_sample)

# The paper's data set 2 with measurement noise under paper5: 14 quantities
# undetermined (tests/cli/CMakeLists.txt calibrate_paper_noise): red.
probecal_cli_test(NAME calibrate_report_undetermined CODE 0
  ARGS calibrate ${out}/paper_exp2_noise.csv --sphere-radius 25 --model paper5
       --tip-radius 5 --initial-matrix 1,0,0,0,1,0,0,0,1
       --report ${rep}/undetermined.svg
  STDOUT "NOT DETERMINED")
probecal_report_requires(calibrate_report_undetermined paper_data)
set_tests_properties(cli.calibrate_report_undetermined PROPERTIES
  FIXTURES_SETUP report_undetermined)
probecal_svg_check(NAME calibrate_report_undetermined_svg
  SVG ${rep}/undetermined.svg TRACES 3 UNDETERMINED ON
  REQUIRES report_undetermined)

# The solver fails (exit 3): no report is written.
probecal_cli_test(NAME calibrate_report_solver_fails CODE 3
  ARGS calibrate ${out}/paper_exp2_noise.csv --sphere-radius 25
       --report ${rep}/failed.svg
  STDERR "non-physical optimum" NO_FILE ${rep}/failed.svg)
probecal_report_requires(calibrate_report_solver_fails paper_data)
probecal_cli_test(NAME calibrate_report_unwritable CODE 2
  ARGS calibrate ${data}/sample.csv --sphere-radius 25
       --report ${rep}/no_such_dir/r.svg
  STDERR "--report: .*no_such_dir" NO_FILE ${rep}/no_such_dir/r.svg)
probecal_report_requires(calibrate_report_unwritable)

# Bad inputs: exit 2, the message names the file or option, nothing written.
probecal_cli_test(NAME report_missing_calibration CODE 2
  ARGS report ${bad}/does_not_exist.json ${data}/sample.csv -o ${rep}/m1.svg
  STDERR "does_not_exist.json" NO_FILE ${rep}/m1.svg)
probecal_cli_test(NAME report_calibration_not_json CODE 2
  ARGS report ${data}/sample.csv ${data}/sample.csv -o ${rep}/m2.svg
  STDERR "sample.csv:1:" NO_FILE ${rep}/m2.svg)
probecal_cli_test(NAME report_missing_data CODE 2
  ARGS report ${rep}/cal.json ${bad}/does_not_exist.csv -o ${rep}/m3.svg
  STDERR "does_not_exist.csv" NO_FILE ${rep}/m3.svg)
probecal_cli_test(NAME report_bad_csv CODE 2
  ARGS report ${rep}/cal.json ${bad}/bad_value.csv -o ${rep}/m4.svg
  STDERR "bad_value.csv:4:5:" NO_FILE ${rep}/m4.svg)
probecal_cli_test(NAME report_binary_csv CODE 2
  ARGS report ${rep}/cal.json ${bad}/binary.csv -o ${rep}/m5.svg
  STDERR "binary.csv:[0-9]+:[0-9]+:" NO_FILE ${rep}/m5.svg)
probecal_cli_test(NAME report_unwritable CODE 2
  ARGS report ${rep}/cal.json ${data}/sample.csv -o ${rep}/no_such_dir/r.svg
  STDERR "-o: .*no_such_dir" NO_FILE ${rep}/no_such_dir/r.svg)
probecal_cli_test(NAME report_missing_output CODE 2
  ARGS report ${rep}/cal.json ${data}/sample.csv STDERR "--output")
probecal_cli_test(NAME report_unknown_flag CODE 2
  ARGS report ${rep}/cal.json ${data}/sample.csv -o ${rep}/m6.svg --frobnicate
  STDERR "frobnicate" NO_FILE ${rep}/m6.svg)
foreach(t calibration_not_json missing_data bad_csv binary_csv unwritable
          missing_output unknown_flag)
  probecal_report_requires(report_${t} report_cal)
endforeach()
probecal_report_requires(report_missing_calibration)

# Data with a head orientation the calibration lacks (sample.csv has one).
probecal_cli_test(NAME report_offsets_data CODE 0
  ARGS simulate -o ${rep}/offsets.csv --points-per-circle 16
       --offsets 10,0,0)
probecal_report_provides(report_offsets_data report_offsets_data)
probecal_cli_test(NAME report_orientation_mismatch CODE 2
  ARGS report ${rep}/cal.json ${rep}/offsets.csv -o ${rep}/m7.svg
  STDERR "offsets.csv with calibration .*cal.json: point [0-9]+ has head orientation 1, but the calibration has offsets for orientation 0 only"
  NO_FILE ${rep}/m7.svg)
probecal_report_requires(report_orientation_mismatch report_cal
  report_offsets_data)

# A failed run leaves an existing report as it was (written whole or not at
# all): report_sample's SVG, copied, then a bad run onto it.
add_test(NAME cli.report_keep_copy
  COMMAND ${CMAKE_COMMAND} -E copy ${rep}/sample.svg ${rep}/sample.copy.svg)
set_tests_properties(cli.report_keep_copy PROPERTIES LABELS cli
  FIXTURES_REQUIRED report_sample FIXTURES_SETUP report_keep_copy)
probecal_cli_test(NAME report_keep_bad_run CODE 2
  ARGS report ${rep}/cal.json ${bad}/bad_value.csv -o ${rep}/sample.svg
  STDERR "bad_value.csv")
probecal_report_requires(report_keep_bad_run report_keep_copy)
set_tests_properties(cli.report_keep_bad_run PROPERTIES
  FIXTURES_SETUP report_keep_bad_run)
add_test(NAME cli.report_keep_unchanged
  COMMAND ${CMAKE_COMMAND} -DA=${rep}/sample.svg -DB=${rep}/sample.copy.svg
          -DEXPECT=same -P ${CMAKE_CURRENT_SOURCE_DIR}/compare_outputs.cmake)
set_tests_properties(cli.report_keep_unchanged PROPERTIES LABELS cli
  FIXTURES_REQUIRED "report_keep_copy;report_keep_bad_run")
