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
  STDOUT "CAL.json.*--format.*c-header.*--precision.*--name.*--force.*Example:")

# The hand-written calibration of the apply tests: the header's exact text,
# in double and in float. Its id is the FNV-1a 64 of rot90_cal.json's bytes;
# it has no date.
probecal_export_test(NAME export_rot90 CODE 0
  ARGS export ${apply_in}/rot90_cal.json --format c-header
       -o ${export_out}/rot90.h)
set_property(TEST cli.export_rot90 APPEND PROPERTY FIXTURES_SETUP export_rot90)
probecal_compare_test(export_rot90_text export_rot90
  ${export_out}/rot90.h ${export_in}/rot90_expected.h)
probecal_export_test(NAME export_rot90_float CODE 0
  ARGS export ${apply_in}/rot90_cal.json --format c-header --precision float
       -o ${export_out}/rot90_float.h)
set_property(TEST cli.export_rot90_float APPEND PROPERTY
  FIXTURES_SETUP export_rot90_float)
probecal_compare_test(export_rot90_float_text export_rot90_float
  ${export_out}/rot90_float.h ${export_in}/rot90_float_expected.h)
probecal_cli_test(NAME export_to_stdout CODE 0
  ARGS export ${apply_in}/rot90_cal.json --format c-header -o -
  STDOUT "#ifndef PROBECAL_CALIBRATION_H_.*static const probecal_calibration PROBECAL_CALIBRATION = [{].*#endif")
probecal_cli_test(NAME export_name CODE 0
  ARGS export ${apply_in}/rot90_cal.json --format c-header --name stylus_2 -o -
  STDOUT "#define stylus_2_ID UINT64_C[(]0x2e6a170d48922318[)]\n#define stylus_2_MODEL \"linear\"\n#define stylus_2_CALIBRATED_AT \"\".*static const probecal_calibration stylus_2 = [{]")
probecal_cli_test(NAME export_date CODE 0
  ARGS export ${export_in}/rot90_dated_cal.json --format c-header -o -
  STDOUT " [*]   date          2026-12-17T11:42:28Z\n.*#define PROBECAL_CALIBRATION_CALIBRATED_AT \"2026-12-17T11:42:28Z\"")

# calibrate records its date, SOURCE_DATE_EPOCH's when set; export shows it.
probecal_export_test(NAME export_calibrate_date CODE 0
  ARGS calibrate ${data}/sample.csv --sphere-radius 25
       --json ${export_out}/dated_sample_cal.json)
set_tests_properties(cli.export_calibrate_date PROPERTIES
  ENVIRONMENT SOURCE_DATE_EPOCH=951782400
  FIXTURES_SETUP export_dated_sample)
probecal_cli_test(NAME export_calibrate_date_shown CODE 0
  ARGS export ${export_out}/dated_sample_cal.json --format c-header -o -
  STDOUT " [*]   date          2000-02-29T00:00:00Z\n")
set_tests_properties(cli.export_calibrate_date_shown PROPERTIES
  FIXTURES_REQUIRED export_dated_sample)
probecal_export_test(NAME export_calibrate_bad_date CODE 2
  ARGS calibrate ${data}/sample.csv --sphere-radius 25
       --json ${export_out}/never.json
  STDERR "SOURCE_DATE_EPOCH is 'yesterday'; expected the seconds since 1970-01-01T00:00:00Z, a decimal integer from 0 to 253402300799"
  NO_FILE ${export_out}/never.json)
set_tests_properties(cli.export_calibrate_bad_date PROPERTIES
  ENVIRONMENT SOURCE_DATE_EPOCH=yesterday)

# What the data do not determine, or a model that does not fit them: exit 2
# and no file, unless --force (a warning, and the header says so).
probecal_export_test(NAME export_undetermined_refused CODE 2
  ARGS export ${export_in}/three_orientations_cal.json --format c-header
       -o ${export_out}/never.h
  STDERR "three_orientations_cal.json: refusing to export a calibration unfit for measurement: the data do not determine it [(]offsets.2..1.[)]; --force exports it all the same"
  NO_FILE ${export_out}/never.h)
probecal_export_test(NAME export_inadequate_refused CODE 2
  ARGS export ${export_in}/rot90_inadequate_cal.json --format c-header
       -o ${export_out}/never.h
  STDERR "rot90_inadequate_cal.json: refusing to export a calibration unfit for measurement: the model does not fit the data [(]failed: orientation_means [(]orientation 1's mean residual is 0.4 um off the others'[)][)]; --force exports it all the same"
  NO_FILE ${export_out}/never.h)
probecal_cli_test(NAME export_undetermined_forced CODE 0
  ARGS export ${export_in}/three_orientations_cal.json --format c-header
       --force -o -
  STDOUT "determined    NO [(]not determined by the data: offsets.2..1.[)]\n [*]   adequate      yes\n.* [*] EXPORTED WITH --force: unfit for measurement: the data do not\n [*] determine it [(]offsets.2..1.[)][.]\n"
  STDERR "warning: --force: [^ ]*three_orientations_cal.json is unfit for measurement: the data do not determine it [(]offsets.2..1.[)]; exported all the same")
probecal_cli_test(NAME export_inadequate_forced CODE 0
  ARGS export ${export_in}/rot90_inadequate_cal.json --format c-header
       --force -o -
  STDOUT "determined    yes\n [*]   adequate      NO [(]failed: orientation_means[)]\n.*EXPORTED WITH --force: unfit for measurement: the model does not"
  STDERR "warning: --force: [^ ]*rot90_inadequate_cal.json is unfit for measurement: the model does not fit the data")

# A firmware build: a C file compiled against the exported header and the
# C API archive reproduces apply's tip centres and surface points, in both
# precisions.
function(probecal_c_export_test name cal data stride precision)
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
            -DPRECISION=${precision} "-DEXPORT_ARGS=${ARGN}"
            -DWORK=${export_out}/${name}
            -P ${export_in}/check_c_export.cmake)
  set_tests_properties(cli.${name} PROPERTIES LABELS cli
    FIXTURES_REQUIRED export_dir
    PASS_REGULAR_EXPRESSION "points: the C API with the exported header agrees with apply")
endfunction()
probecal_c_export_test(export_c_three_orientations
  ${export_in}/three_orientations_cal.json ${export_in}/three_orientations.csv 1
  double --force)
probecal_c_export_test(export_c_three_orientations_float
  ${export_in}/three_orientations_cal.json ${export_in}/three_orientations.csv 1
  float --force)
probecal_c_export_test(export_c_sample
  ${out}/sample_cal.json ${data}/sample.csv 25 double)
probecal_c_export_test(export_c_sample_float
  ${out}/sample_cal.json ${data}/sample.csv 25 float)
set_property(TEST cli.export_c_sample cli.export_c_sample_float APPEND
  PROPERTY FIXTURES_REQUIRED sample_calibration)

# The header's compile-time guards: the C API version, the orientation
# capacity, C not C++.
add_test(NAME cli.export_c_guards
  COMMAND ${CMAKE_COMMAND} "-DPROBECAL=$<TARGET_FILE:probecal_cli>"
          "-DC_COMPILER=${CMAKE_C_COMPILER}"
          "-DCXX_COMPILER=${CMAKE_CXX_COMPILER}"
          "-DINCLUDE_DIR=${PROJECT_SOURCE_DIR}/include"
          -DCAL=${apply_in}/rot90_cal.json -DORIENTATIONS=2
          -DWORK=${export_out}/export_c_guards
          -P ${export_in}/check_c_errors.cmake)
set_tests_properties(cli.export_c_guards PROPERTIES LABELS cli
  FIXTURES_REQUIRED export_dir
  PASS_REGULAR_EXPRESSION "the header's guards hold")

# Two styli in one translation unit: --name keeps their headers apart.
add_test(NAME cli.export_c_two_styli
  COMMAND ${CMAKE_COMMAND} "-DPROBECAL=$<TARGET_FILE:probecal_cli>"
          "-DC_COMPILER=${CMAKE_C_COMPILER}"
          "-DC_FLAGS=${CMAKE_C_FLAGS} ${CMAKE_EXE_LINKER_FLAGS}"
          "-DINCLUDE_DIR=${PROJECT_SOURCE_DIR}/include"
          "-DCORE_C=$<TARGET_FILE:probecal_core_c>"
          "-DC_SOURCE=${export_in}/two_styli.c"
          -DCAL_A=${apply_in}/rot90_cal.json
          -DCAL_B=${export_in}/three_orientations_cal.json
          -DWORK=${export_out}/export_c_two_styli
          -P ${export_in}/check_two_styli.cmake)
set_tests_properties(cli.export_c_two_styli PROPERTIES LABELS cli
  FIXTURES_REQUIRED export_dir
  PASS_REGULAR_EXPRESSION "two styli in one translation unit")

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
probecal_export_test(NAME export_unknown_precision CODE 2
  ARGS export ${apply_in}/rot90_cal.json --format c-header --precision half
       -o ${export_out}/never.h
  STDERR "--precision: half not in [{]double,float[}]"
  NO_FILE ${export_out}/never.h)
# --name: a C identifier, not a keyword, not reserved, not the C API's.
foreach(case
    "9lives|starts with a digit; a C identifier starts with a letter"
    "stylus-a|is not a C identifier [(]ASCII letters, digits and _[)]"
    "int|is a C keyword"
    "_x|starts with an underscore: such names at file scope are reserved"
    "__x|starts with an underscore"
    "probecal_calibration|is in the C API's namespace"
    "aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa|has 49 characters; at most 48")
  string(REPLACE "|" ";" case "${case}")
  list(GET case 0 name)
  list(GET case 1 why)
  string(SUBSTRING "${name}" 0 12 label)
  probecal_export_test(NAME export_bad_name_${label} CODE 2
    ARGS export ${apply_in}/rot90_cal.json --format c-header --name ${name}
         -o ${export_out}/never.h
    STDERR "probecal export: --name '${name}' ${why}"
    NO_FILE ${export_out}/never.h)
endforeach()
probecal_calibration_variant(rot90_huge_offset ${apply_in}/rot90_cal.json
  "SET|offsets|1|0|1e39")
probecal_export_test(NAME export_float_out_of_range CODE 2
  ARGS export ${variants}/rot90_huge_offset.json --format c-header
       --precision float -o ${export_out}/never.h
  STDERR "rot90_huge_offset.json: --precision float: the calibration holds values beyond float's range"
  NO_FILE ${export_out}/never.h)
set_property(TEST cli.export_float_out_of_range APPEND PROPERTY
  FIXTURES_REQUIRED variant_rot90_huge_offset)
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

# A frame per orientation, a tip per orientation and the quadratic model, end
# to end on the studies' independently generated scans (tests/studies):
# calibrate writes JSON version 2, and the C API with the exported header
# reproduces apply's tip centres and surface points, each orientation with
# its own frame, tip radius and Q, in both precisions. (The quadratic
# study's Q entries are each known to a few um only, so its calibration is
# not determined: --force exports it.)
if(PROBECAL_BUILD_SIM_TESTS)
  set(studies_data ${PROJECT_BINARY_DIR}/tests/studies/data)
  foreach(study "head|frame|linear" "star|tip|linear"
                "quadratic|offset|quadratic")
    string(REPLACE "|" ";" study "${study}")
    list(GET study 0 name)
    list(GET study 1 orientations)
    list(GET study 2 model)
    probecal_cli_test(NAME calibrate_study_${name} CODE 0
      ARGS calibrate ${studies_data}/${name}.csv --sphere-radius 25
           --orientations ${orientations} --model ${model}
           --json ${export_out}/study_${name}_cal.json)
    set_tests_properties(cli.calibrate_study_${name} PROPERTIES
      FIXTURES_REQUIRED "probecal_studies_data;export_dir"
      FIXTURES_SETUP study_${name}_calibration)
    set(force)
    if(model STREQUAL "quadratic")
      set(force --force)
    endif()
    foreach(precision double float)
      probecal_c_export_test(export_c_study_${name}_${precision}
        ${export_out}/study_${name}_cal.json ${studies_data}/${name}.csv 7
        ${precision} ${force})
      set_property(TEST cli.export_c_study_${name}_${precision} APPEND
        PROPERTY FIXTURES_REQUIRED
          "probecal_studies_data;study_${name}_calibration")
    endforeach()
  endforeach()
endif()
