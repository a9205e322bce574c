# --- apply -------------------------------------------------------------------
# Included by tests/cli/CMakeLists.txt: probecal_cli_test, ${data}, ${bad} and
# ${out} are defined there. Inputs are in apply/; outputs go to ${out}/apply,
# emptied first, so that a file left by an earlier run can neither satisfy nor
# fail a test.
set(apply_in ${CMAKE_CURRENT_SOURCE_DIR}/apply)
set(apply_out ${out}/apply)
add_test(NAME cli.apply_fresh_dir
  COMMAND ${CMAKE_COMMAND} -DDIR=${apply_out} -P ${apply_in}/fresh_dir.cmake)
set_tests_properties(cli.apply_fresh_dir PROPERTIES
  LABELS cli FIXTURES_SETUP apply_dir)
# The sample calibration that cli.calibrate_sample writes, as a fixture.
set_property(TEST cli.calibrate_sample APPEND PROPERTY
  FIXTURES_SETUP sample_calibration)

# probecal_apply_test(<probecal_cli_test arguments>): writes into ${apply_out}.
function(probecal_apply_test)
  cmake_parse_arguments(ARG "" "NAME" "" ${ARGN})
  probecal_cli_test(NAME ${ARG_NAME} ${ARG_UNPARSED_ARGUMENTS})
  set_property(TEST cli.${ARG_NAME} APPEND PROPERTY FIXTURES_REQUIRED apply_dir)
endfunction()
# probecal_compare_test(<name> <fixture> <file> <expected file>)
function(probecal_compare_test name fixture file expected)
  add_test(NAME cli.${name}
    COMMAND ${CMAKE_COMMAND} -E compare_files ${file} ${expected})
  set_tests_properties(cli.${name} PROPERTIES LABELS cli
    FIXTURES_REQUIRED ${fixture})
endfunction()

# probecal_calibration_variant(<name> <fixture.json> <edit>...): the test
# cli.variant_<name> (fixture variant_<name>) writes ${variants}/<name>.json,
# the fixture with the edits of write_calibration_variant.cmake.
set(variants ${out}/calibration_variants)
function(probecal_calibration_variant name fixture)
  string(REPLACE ";" "~" edits "${ARGN}")
  add_test(NAME cli.variant_${name}
    COMMAND ${CMAKE_COMMAND} -DIN=${fixture} -DOUT=${variants}/${name}.json
            "-DEDITS=${edits}"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/write_calibration_variant.cmake)
  set_tests_properties(cli.variant_${name} PROPERTIES LABELS cli
    FIXTURES_SETUP variant_${name})
endfunction()

probecal_cli_test(NAME apply_help CODE 0 ARGS apply --help
  STDOUT "CAL.json.*DATA.csv.*--surface.*--min-deflection.*Examples:")

# A hand-written calibration (A a 90 degree turn about z, so a transposed
# matrix shows; two orientations; r = 2.5) on a hand-made scan whose values
# add exactly in binary: the expected files are worked out by hand. The
# scan's extra columns (before, after, quoted, empty), its spacing and its
# number spellings ("+5", " 1.50 ") come out verbatim; comments and blank
# lines go.
probecal_apply_test(NAME apply_tiny_surface CODE 0
  ARGS apply ${apply_in}/rot90_cal.json ${apply_in}/tiny.csv
       -o ${apply_out}/tiny_surface.csv --surface
  STDOUT "tiny_surface.csv: 4 points, tip centres and surface points"
  STDERR "warning: 1 of 4 points have a deflection .A p. below 0.001 mm: no contact direction, qx,qy,qz left empty \\(first at [^ ]*tiny.csv:6\\)")
set_property(TEST cli.apply_tiny_surface APPEND PROPERTY
  FIXTURES_SETUP apply_tiny_surface)
probecal_compare_test(apply_tiny_surface_values apply_tiny_surface
  ${apply_out}/tiny_surface.csv ${apply_in}/tiny_surface_expected.csv)

probecal_apply_test(NAME apply_tiny CODE 0
  ARGS apply ${apply_in}/rot90_cal.json ${apply_in}/tiny.csv
       -o ${apply_out}/tiny.csv)
set_property(TEST cli.apply_tiny APPEND PROPERTY FIXTURES_SETUP apply_tiny)
probecal_compare_test(apply_tiny_values apply_tiny
  ${apply_out}/tiny.csv ${apply_in}/tiny_expected.csv)

probecal_cli_test(NAME apply_to_stdout CODE 0
  ARGS apply ${apply_in}/rot90_cal.json ${apply_in}/tiny.csv -o -
  STDOUT "^label,sx,sy,sz,px,py,pz,orientation,note,x,y,z.a,10,20,30,0[.]375,0[.]5,0,0,first,9[.]5,20[.]375,30.*d,[+]5,6,7,0,0[.]625,0,1,,4[.]875,5[.]75,9.$")
probecal_cli_test(NAME apply_min_deflection CODE 0
  ARGS apply ${apply_in}/rot90_cal.json ${apply_in}/tiny.csv -o - --surface
       --min-deflection 0.5
  STDOUT "first,9[.]5,20[.]375,30,11[.]5,18[.]875,30.*kept verbatim\",2,-2[.]25,2,,,"
  STDERR "2 of 4 points .* below 0.5 mm")

# Seventeen orientations: more than the C API holds, fine for apply (and
# refused by export, export_tests.cmake). rot90_cal.json with A = I and the
# offsets k (k, -k, k/2), k = 0..16.
set(offsets "[0.0, 0.0, 0.0]")
set(offsets_sd "[0.0, 0.0, 0.0]")
foreach(k RANGE 1 16)
  math(EXPR half "${k} / 2")
  math(EXPR odd "${k} % 2")
  if(odd)
    set(half "${half}.5")
  else()
    set(half "${half}.0")
  endif()
  string(APPEND offsets ", [${k}.0, -${k}.0, ${half}]")
  string(APPEND offsets_sd ", [2e-05, 2e-05, 2e-05]")
endforeach()
probecal_calibration_variant(seventeen_orientations_cal
  ${apply_in}/rot90_cal.json
  "SET|matrix|[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]"
  "SET|model_parameters|[1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]"
  "SET|axes|{\"x\": [1.0, 0.0, 0.0], \"y\": [0.0, 1.0, 0.0], \"z\": [0.0, 0.0, 1.0]}"
  "SET|offsets|[${offsets}]"
  "SET|std_dev|offsets|[${offsets_sd}]")
# CRLF in, LF out.
probecal_cli_test(NAME apply_seventeen_orientations CODE 0
  ARGS apply ${variants}/seventeen_orientations_cal.json
       ${apply_in}/seventeen_orientations.csv -o -
  STDOUT "^sx,sy,sz,px,py,pz,orientation,x,y,z\n1,2,3,0[.]5,0,0,16,17[.]5,-14,11\n1,2,3,0[.]5,0,0,0,1[.]5,2,3\n$")
set_property(TEST cli.apply_seventeen_orientations APPEND PROPERTY
  FIXTURES_REQUIRED variant_seventeen_orientations_cal)

# The sample calibration on its own scan: rows verbatim, tip centres on the
# calibrated sphere to the calibration's residuals, surface points one tip
# radius inside them.
probecal_apply_test(NAME apply_sample CODE 0
  ARGS apply ${out}/sample_cal.json ${data}/sample.csv
       -o ${apply_out}/sample.csv --surface
  STDOUT "sample.csv: [0-9]+ points, tip centres and surface points")
set_property(TEST cli.apply_sample APPEND PROPERTY
  FIXTURES_REQUIRED sample_calibration)
set_property(TEST cli.apply_sample APPEND PROPERTY FIXTURES_SETUP apply_sample)
add_test(NAME cli.apply_sample_on_sphere
  COMMAND ${CMAKE_COMMAND} -DCAL=${out}/sample_cal.json
          -DDATA=${data}/sample.csv -DOUT=${apply_out}/sample.csv
          -P ${apply_in}/check_on_sphere.cmake)
set_tests_properties(cli.apply_sample_on_sphere PROPERTIES LABELS cli
  FIXTURES_REQUIRED "apply_sample;sample_calibration")

# Bad input: exit 2, a message naming the problem, no output file.
probecal_apply_test(NAME apply_missing_calibration CODE 2
  ARGS apply ${apply_in}/does_not_exist.json ${apply_in}/tiny.csv
       -o ${apply_out}/never.csv
  STDERR "cannot open '[^']*does_not_exist.json'" NO_FILE ${apply_out}/never.csv)
probecal_apply_test(NAME apply_missing_data CODE 2
  ARGS apply ${apply_in}/rot90_cal.json ${apply_in}/does_not_exist.csv
       -o ${apply_out}/never.csv
  STDERR "cannot open '[^']*does_not_exist.csv'" NO_FILE ${apply_out}/never.csv)
probecal_apply_test(NAME apply_calibration_is_a_directory CODE 2
  ARGS apply ${apply_in} ${apply_in}/tiny.csv -o ${apply_out}/never.csv
  STDERR "cannot read '[^']*apply': is a directory"
  NO_FILE ${apply_out}/never.csv)
probecal_apply_test(NAME apply_calibration_not_json CODE 2
  ARGS apply ${data}/sample.csv ${apply_in}/tiny.csv -o ${apply_out}/never.csv
  STDERR "sample.csv:1:1: not valid JSON" NO_FILE ${apply_out}/never.csv)
# Each bad calibration is rot90_cal.json with one defect, the edit beside
# the message it gives.
foreach(case
    "syntax|TRUNCATE|411|bad_syntax.json:31:2: not valid JSON: syntax error while parsing value - unexpected end of input"
    "missing_key|REMOVE|tip_radius|bad_missing_key.json: missing key 'tip_radius'"
    "matrix_shape|REMOVE|matrix|2|bad_matrix_shape.json: key 'matrix': expected 3 rows of 3 numbers, got an array of 2 elements"
    "null_value|SET|sphere_center|1|null|bad_null_value.json: key 'sphere_center.1.': expected a finite number, got null"
    "unknown_model|SET|model|\"cubic\"|bad_unknown_model.json: key 'model': unknown model 'cubic'"
    "offset0|SET|offsets|0|2|0.001|bad_offset0.json: key 'offsets.0.': the reference orientation's offset must be .0, 0, 0."
    "format|SET|format|\"probecal-truth\"|bad_format.json: key 'format': expected 'probecal-calibration', got 'probecal-truth'"
    "tip_radius|SET|tip_radius|-2.5|bad_tip_radius.json: key 'tip_radius': must be positive")
  # name|edit...|message: the message is after the last '|'.
  string(FIND "${case}" "|" bar)
  string(SUBSTRING "${case}" 0 ${bar} name)
  string(FIND "${case}" "|" last REVERSE)
  math(EXPR edit_begin "${bar} + 1")
  math(EXPR edit_length "${last} - ${bar} - 1")
  math(EXPR last "${last} + 1")
  string(SUBSTRING "${case}" ${edit_begin} ${edit_length} edit)
  string(SUBSTRING "${case}" ${last} -1 message)
  probecal_calibration_variant(bad_${name} ${apply_in}/rot90_cal.json "${edit}")
  probecal_apply_test(NAME apply_bad_calibration_${name} CODE 2
    ARGS apply ${variants}/bad_${name}.json ${apply_in}/tiny.csv
         -o ${apply_out}/never.csv
    STDERR "${message}" NO_FILE ${apply_out}/never.csv)
  set_property(TEST cli.apply_bad_calibration_${name} APPEND PROPERTY
    FIXTURES_REQUIRED variant_bad_${name})
endforeach()
probecal_apply_test(NAME apply_orientation_not_in_calibration CODE 2
  ARGS apply ${apply_in}/rot90_cal.json ${apply_in}/orientation_not_in_cal.csv
       -o ${apply_out}/never.csv
  STDERR "orientation_not_in_cal.csv:3:16: orientation 2 is not in the calibration [^ ]*rot90_cal.json \\(it holds orientations 0 to 1\\)"
  NO_FILE ${apply_out}/never.csv)
probecal_apply_test(NAME apply_clashing_column CODE 2
  ARGS apply ${apply_in}/rot90_cal.json ${apply_in}/clashing_column.csv
       -o ${apply_out}/never.csv
  STDERR "clashing_column.csv:1:19: column 'x' clashes with an output column"
  NO_FILE ${apply_out}/never.csv)
probecal_apply_test(NAME apply_bad_value CODE 2
  ARGS apply ${apply_in}/rot90_cal.json ${apply_in}/bad_value.csv
       -o ${apply_out}/never.csv
  STDERR "bad_value.csv:2:16: expected a number in column py, got 'zero'"
  NO_FILE ${apply_out}/never.csv)
probecal_apply_test(NAME apply_upper_case_column CODE 2
  ARGS apply ${apply_in}/rot90_cal.json ${apply_in}/upper_case_column.csv
       -o ${apply_out}/never.csv
  STDERR "upper_case_column.csv:1:4: unknown column 'Sy'.*lower case"
  NO_FILE ${apply_out}/never.csv)
probecal_cli_test(NAME apply_binary_data CODE 2
  ARGS apply ${apply_in}/rot90_cal.json ${bad}/binary.csv -o -
  STDERR "binary.csv:[0-9]+:[0-9]+:")
probecal_apply_test(NAME apply_unknown_flag CODE 2
  ARGS apply ${apply_in}/rot90_cal.json ${apply_in}/tiny.csv
       -o ${apply_out}/never.csv --frobnicate
  STDERR "frobnicate" NO_FILE ${apply_out}/never.csv)
probecal_cli_test(NAME apply_missing_output CODE 2
  ARGS apply ${apply_in}/rot90_cal.json ${apply_in}/tiny.csv
  STDERR "--output is required")
probecal_cli_test(NAME apply_min_deflection_needs_surface CODE 2
  ARGS apply ${apply_in}/rot90_cal.json ${apply_in}/tiny.csv -o -
       --min-deflection 0.01
  STDERR "--min-deflection requires --surface")
probecal_cli_test(NAME apply_negative_min_deflection CODE 2
  ARGS apply ${apply_in}/rot90_cal.json ${apply_in}/tiny.csv -o - --surface
       --min-deflection -1
  STDERR "--min-deflection: expected a non-negative number of mm, got '-1'")
probecal_apply_test(NAME apply_output_unwritable CODE 2
  ARGS apply ${apply_in}/rot90_cal.json ${apply_in}/tiny.csv
       -o ${apply_out}/no_such_dir/out.csv
  STDERR "no_such_dir" NO_FILE ${apply_out}/no_such_dir/out.csv)
# An output naming an input is refused (on a copy: a regression must not
# overwrite the test data).
add_test(NAME cli.apply_copy_input
  COMMAND ${CMAKE_COMMAND} -E copy ${apply_in}/tiny.csv ${apply_out}/copy.csv)
set_tests_properties(cli.apply_copy_input PROPERTIES LABELS cli
  FIXTURES_REQUIRED apply_dir FIXTURES_SETUP apply_copy)
probecal_cli_test(NAME apply_output_is_input CODE 2
  ARGS apply ${apply_in}/rot90_cal.json ${apply_out}/copy.csv
       -o ${apply_out}/copy.csv
  STDERR "names an input file; refusing to overwrite it")
set_tests_properties(cli.apply_output_is_input PROPERTIES
  FIXTURES_REQUIRED apply_copy)
add_test(NAME cli.apply_output_is_input_unchanged
  COMMAND ${CMAKE_COMMAND} -E compare_files ${apply_out}/copy.csv
          ${apply_in}/tiny.csv)
set_tests_properties(cli.apply_output_is_input_unchanged PROPERTIES
  LABELS cli FIXTURES_REQUIRED apply_copy DEPENDS cli.apply_output_is_input)

# Any number of points, none included: the header alone, and a warning.
probecal_cli_test(NAME apply_no_rows CODE 0
  ARGS apply ${apply_in}/rot90_cal.json ${apply_in}/header_only.csv -o -
  STDOUT "^sx,sy,sz,px,py,pz,orientation,note,x,y,z\n$"
  STDERR "warning: [^ ]*header_only.csv has no data rows")
