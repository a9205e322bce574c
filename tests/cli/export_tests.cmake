# --- export ------------------------------------------------------------------
# Included by tests/cli/CMakeLists.txt after apply_tests.cmake (whose helpers,
# fixtures and calibration variants it uses). Inputs are in export/; outputs go to ${out}/export,
# emptied first.
set(export_in ${CMAKE_CURRENT_SOURCE_DIR}/export)
set(export_out ${out}/export)
add_test(NAME cli.export_fresh_dir
  COMMAND ${CMAKE_COMMAND} -DDIR=${export_out} -P ${apply_in}/fresh_dir.cmake)
set_tests_properties(cli.export_fresh_dir PROPERTIES
  LABELS cli FIXTURES_SETUP export_dir)

function(probecal_export_test)
  cmake_parse_arguments(ARG "" "NAME" "" ${ARGN})
  probecal_cli_test(NAME ${ARG_NAME} ${ARG_UNPARSED_ARGUMENTS})
  set_property(TEST cli.${ARG_NAME} APPEND PROPERTY
    FIXTURES_REQUIRED export_dir)
endfunction()

probecal_cli_test(NAME export_help CODE 0 ARGS export --help
  STDOUT "CAL.json.*--format.*c-header.*Example:")

# The hand-written calibration of the apply tests: the header's exact text.
probecal_export_test(NAME export_rot90 CODE 0
  ARGS export ${apply_in}/rot90_cal.json --format c-header
       -o ${export_out}/rot90.h)
set_property(TEST cli.export_rot90 APPEND PROPERTY FIXTURES_SETUP export_rot90)
probecal_compare_test(export_rot90_text export_rot90
  ${export_out}/rot90.h ${export_in}/rot90_expected.h)
probecal_cli_test(NAME export_to_stdout CODE 0
  ARGS export ${apply_in}/rot90_cal.json --format c-header -o -
  STDOUT "#ifndef PROBECAL_CALIBRATION_H_.*static const probecal_calibration PROBECAL_CALIBRATION = [{].*#endif")
probecal_cli_test(NAME export_undetermined_warning CODE 0
  ARGS export ${export_in}/three_orientations_cal.json --format c-header -o -
  STDOUT "determined    NO [(]not determined by the data: offsets.2..1.[)]"
  STDERR "warning: [^ ]*three_orientations_cal.json is not determined by its data")

# A firmware build: a C file compiled against the exported header and the
# C API archive reproduces apply's tip centres and surface points.
function(probecal_c_export_test name cal data stride)
  add_test(NAME cli.${name}
    COMMAND ${CMAKE_COMMAND} "-DPROBECAL=$<TARGET_FILE:probecal_cli>"
            "-DC_COMPILER=${CMAKE_C_COMPILER}"
            # The build's own flags: a sanitizer build's archive needs its
            # runtime at link time (the asan preset).
            "-DC_FLAGS=${CMAKE_C_FLAGS} ${CMAKE_EXE_LINKER_FLAGS}"
            "-DINCLUDE_DIR=${PROJECT_SOURCE_DIR}/include"
            "-DCORE_C=$<TARGET_FILE:probecal_core_c>"
            "-DC_SOURCE=${export_in}/check_point.c"
            -DCAL=${cal} -DDATA=${data} -DSTRIDE=${stride}
            -DWORK=${export_out}/${name}
            -P ${export_in}/check_c_export.cmake)
  set_tests_properties(cli.${name} PROPERTIES LABELS cli
    FIXTURES_REQUIRED export_dir
    PASS_REGULAR_EXPRESSION "points: the C API with the exported header agrees with apply")
endfunction()
probecal_c_export_test(export_c_three_orientations
  ${export_in}/three_orientations_cal.json ${export_in}/three_orientations.csv 1)
probecal_c_export_test(export_c_sample
  ${out}/sample_cal.json ${data}/sample.csv 25)
set_property(TEST cli.export_c_sample APPEND PROPERTY
  FIXTURES_REQUIRED sample_calibration)

# Bad input: exit 2, a message naming the problem, no output file.
probecal_export_test(NAME export_too_many_orientations CODE 2
  ARGS export ${variants}/seventeen_orientations_cal.json --format c-header
       -o ${export_out}/never.h
  STDERR "the calibration has 17 head orientations; the C API [(]probecal/core/c_api.h[)] holds at most PROBECAL_C_MAX_ORIENTATIONS = 16"
  NO_FILE ${export_out}/never.h)
set_property(TEST cli.export_too_many_orientations APPEND PROPERTY
  FIXTURES_REQUIRED variant_seventeen_orientations_cal)
probecal_export_test(NAME export_unknown_format CODE 2
  ARGS export ${apply_in}/rot90_cal.json --format json -o ${export_out}/never.h
  STDERR "--format: json not in [{]c-header[}]" NO_FILE ${export_out}/never.h)
probecal_export_test(NAME export_missing_format CODE 2
  ARGS export ${apply_in}/rot90_cal.json -o ${export_out}/never.h
  STDERR "--format is required" NO_FILE ${export_out}/never.h)
probecal_cli_test(NAME export_missing_output CODE 2
  ARGS export ${apply_in}/rot90_cal.json --format c-header
  STDERR "--output is required")
probecal_export_test(NAME export_unknown_flag CODE 2
  ARGS export ${apply_in}/rot90_cal.json --format c-header
       -o ${export_out}/never.h --frobnicate
  STDERR "frobnicate" NO_FILE ${export_out}/never.h)
probecal_export_test(NAME export_missing_calibration CODE 2
  ARGS export ${export_in}/does_not_exist.json --format c-header
       -o ${export_out}/never.h
  STDERR "cannot open '[^']*does_not_exist.json'" NO_FILE ${export_out}/never.h)
probecal_export_test(NAME export_calibration_not_json CODE 2
  ARGS export ${data}/sample.csv --format c-header -o ${export_out}/never.h
  STDERR "sample.csv:1:1: not valid JSON" NO_FILE ${export_out}/never.h)
probecal_export_test(NAME export_bad_calibration CODE 2
  ARGS export ${variants}/bad_matrix_shape.json --format c-header
       -o ${export_out}/never.h
  STDERR "bad_matrix_shape.json: key 'matrix': expected 3 rows of 3 numbers"
  NO_FILE ${export_out}/never.h)
set_property(TEST cli.export_bad_calibration APPEND PROPERTY
  FIXTURES_REQUIRED variant_bad_matrix_shape)
probecal_export_test(NAME export_output_unwritable CODE 2
  ARGS export ${apply_in}/rot90_cal.json --format c-header
       -o ${export_out}/no_such_dir/probe_cal.h
  STDERR "no_such_dir" NO_FILE ${export_out}/no_such_dir/probe_cal.h)
add_test(NAME cli.export_copy_calibration
  COMMAND ${CMAKE_COMMAND} -E copy ${apply_in}/rot90_cal.json
          ${export_out}/copy.json)
set_tests_properties(cli.export_copy_calibration PROPERTIES LABELS cli
  FIXTURES_REQUIRED export_dir FIXTURES_SETUP export_copy)
probecal_cli_test(NAME export_output_is_calibration CODE 2
  ARGS export ${export_out}/copy.json --format c-header -o ${export_out}/copy.json
  STDERR "names the calibration file; refusing to overwrite it")
set_tests_properties(cli.export_output_is_calibration PROPERTIES
  FIXTURES_REQUIRED export_copy)
add_test(NAME cli.export_output_is_calibration_unchanged
  COMMAND ${CMAKE_COMMAND} -E compare_files ${export_out}/copy.json
          ${apply_in}/rot90_cal.json)
set_tests_properties(cli.export_output_is_calibration_unchanged PROPERTIES
  LABELS cli FIXTURES_REQUIRED export_copy
  DEPENDS cli.export_output_is_calibration)
