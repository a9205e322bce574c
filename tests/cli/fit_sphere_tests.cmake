# --- fit-sphere ------------------------------------------------------------------
# Included by tests/cli/CMakeLists.txt: probecal_cli_test, ${data}, ${bad} and
# ${out} are defined there. Point files in tests/cli/points/; outputs go to
# ${out}/fit_sphere, emptied first.
set(pts ${CMAKE_CURRENT_SOURCE_DIR}/points)
set(fit ${out}/fit_sphere)
add_test(NAME cli.fit_sphere_fresh_dir
  COMMAND ${CMAKE_COMMAND} -DDIR=${fit}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/fresh_dir.cmake)
set_tests_properties(cli.fit_sphere_fresh_dir PROPERTIES
  LABELS cli FIXTURES_SETUP fit_sphere_dir)
function(probecal_fit_sphere_test name)
  probecal_cli_test(NAME ${name} ${ARGN})
  set_tests_properties(cli.${name} PROPERTIES FIXTURES_REQUIRED fit_sphere_dir)
endfunction()

probecal_cli_test(NAME fit_sphere_help CODE 0 ARGS fit-sphere --help
  STDOUT "POINTS.csv.*--radius.*--json.*Examples:.*Exit codes")

# 14 integer points exactly on the sphere (10, -20, 30), radius 5, in a file
# with comments, a blank line, CRLF endings, blanks around the header names and
# a leading '+': the fit is exact, free or with the radius fixed.
probecal_fit_sphere_test(fit_sphere_exact CODE 0
  ARGS fit-sphere ${pts}/sphere_r5.csv --json ${fit}/exact.json
  STDOUT "free radius.*center +10, -20, 30 mm.*radius +5 mm.*rms +0 mm.*count +14")
set_tests_properties(cli.fit_sphere_exact PROPERTIES
  FIXTURES_SETUP fit_sphere_exact)
add_test(NAME cli.fit_sphere_exact_json
  COMMAND ${CMAKE_COMMAND} -DJSON=${fit}/exact.json "-DEXPECT_CENTER=10;-20;30"
          -DEXPECT_RADIUS=5 -DEXPECT_COUNT=14 -DEXPECT_FIXED=OFF
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_fit_sphere_json.cmake)
set_tests_properties(cli.fit_sphere_exact_json PROPERTIES LABELS cli
  FIXTURES_REQUIRED fit_sphere_exact)
probecal_fit_sphere_test(fit_sphere_exact_fixed CODE 0
  ARGS fit-sphere ${pts}/sphere_r5.csv --radius 5 --json ${fit}/fixed.json
  STDOUT "fixed radius.*center +10, -20, 30 mm.*radius +5 mm \\(fixed\\)")
set_tests_properties(cli.fit_sphere_exact_fixed PROPERTIES
  FIXTURES_SETUP fit_sphere_fixed)
add_test(NAME cli.fit_sphere_exact_fixed_json
  COMMAND ${CMAKE_COMMAND} -DJSON=${fit}/fixed.json "-DEXPECT_CENTER=10;-20;30"
          -DEXPECT_RADIUS=5 -DEXPECT_COUNT=14 -DEXPECT_FIXED=ON
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_fit_sphere_json.cmake)
set_tests_properties(cli.fit_sphere_exact_fixed_json PROPERTIES LABELS cli
  FIXTURES_REQUIRED fit_sphere_fixed)

# The NIST least-squares sphere reference pairs (tests/data/nist-sphere,
# README there): probecal fit-sphere writes its JSON, then check_nist_fit
# compares centre and radius with the reference within 2 eps * the largest
# |coordinate| (4.1e-13 mm for sph5, ~1e-15 mm for sph11 and sph14), in exact
# decimal arithmetic (tools/check_nist_fit.cc says why that tolerance). The
# fixed-radius fit at the reference radius (diameter / 2, all its digits) has
# the reference centre.
add_executable(check_nist_fit tools/check_nist_fit.cc)
set(nist ${PROJECT_SOURCE_DIR}/tests/data/nist-sphere)
foreach(case sph5 sph11 sph14 sph5_fixed)
  string(REPLACE "_fixed" "" name ${case})
  set(radius "")
  set(stdout "free radius")
  if(case STREQUAL "sph5_fixed")
    set(radius --radius 3.6228655021172979646)  # 7.2457310042345959292 / 2
    set(stdout "fixed radius")
  endif()
  probecal_fit_sphere_test(fit_sphere_nist_${case}_fit CODE 0
    ARGS fit-sphere ${nist}/${name}.csv ${radius}
         --json ${fit}/${case}.fit.out.json
    STDOUT "${stdout}")
  set_tests_properties(cli.fit_sphere_nist_${case}_fit PROPERTIES
    FIXTURES_SETUP nist_${case})
  add_test(NAME cli.fit_sphere_nist_${case}
    COMMAND check_nist_fit ${nist}/${name}.csv ${nist}/${name}.fit.json
            ${fit}/${case}.fit.out.json)
  set_tests_properties(cli.fit_sphere_nist_${case} PROPERTIES LABELS cli
    FIXTURES_REQUIRED nist_${case})
endforeach()

# Bad inputs: exit 2, the message names the file (file:line:column for bad
# rows) or the option, and no JSON is written.
probecal_fit_sphere_test(fit_sphere_missing_file CODE 2
  ARGS fit-sphere ${bad}/does_not_exist.csv --json ${fit}/b1.json
  STDERR "does_not_exist.csv" NO_FILE ${fit}/b1.json)
probecal_fit_sphere_test(fit_sphere_bad_value CODE 2
  ARGS fit-sphere ${pts}/bad_value.csv --json ${fit}/b2.json
  STDERR "bad_value.csv:4:3: expected a number in column y, got '8.5.1'"
  NO_FILE ${fit}/b2.json)
probecal_fit_sphere_test(fit_sphere_no_header CODE 2
  ARGS fit-sphere ${pts}/no_header.csv
  STDERR "no_header.csv:2:1: unknown column '15'.*header row missing")
probecal_fit_sphere_test(fit_sphere_extra_column CODE 2
  ARGS fit-sphere ${pts}/extra_column.csv
  STDERR "extra_column.csv:1:7: too many columns")
probecal_fit_sphere_test(fit_sphere_too_many_fields CODE 2
  ARGS fit-sphere ${pts}/too_many_fields.csv
  STDERR "too_many_fields.csv:3:10: too many fields")
probecal_fit_sphere_test(fit_sphere_dataset_file CODE 2
  ARGS fit-sphere ${data}/sample.csv STDERR "sample.csv:[0-9]+:1: unknown column 'sx'")
probecal_fit_sphere_test(fit_sphere_binary CODE 2
  ARGS fit-sphere ${bad}/binary.csv STDERR "binary.csv:[0-9]+:[0-9]+:")
probecal_fit_sphere_test(fit_sphere_too_few CODE 2
  ARGS fit-sphere ${pts}/too_few.csv --json ${fit}/b3.json
  STDERR "too_few.csv: .*need at least 4 points.*got 3" NO_FILE ${fit}/b3.json)
probecal_fit_sphere_test(fit_sphere_coplanar CODE 2
  ARGS fit-sphere ${pts}/coplanar.csv --json ${fit}/b4.json
  STDERR "coplanar.csv: .*coplanar" NO_FILE ${fit}/b4.json)
probecal_fit_sphere_test(fit_sphere_negative_radius CODE 2
  ARGS fit-sphere ${pts}/sphere_r5.csv --radius -5 --json ${fit}/b5.json
  STDERR "--radius must be a positive" NO_FILE ${fit}/b5.json)
probecal_fit_sphere_test(fit_sphere_bad_radius CODE 2
  ARGS fit-sphere ${pts}/sphere_r5.csv --radius five STDERR "--radius")
probecal_fit_sphere_test(fit_sphere_unknown_flag CODE 2
  ARGS fit-sphere ${pts}/sphere_r5.csv --frobnicate STDERR "frobnicate")
probecal_fit_sphere_test(fit_sphere_json_unwritable CODE 2
  ARGS fit-sphere ${pts}/sphere_r5.csv --json ${fit}/no_such_dir/fit.json
  STDERR "--json: .*no_such_dir" NO_FILE ${fit}/no_such_dir/fit.json)
