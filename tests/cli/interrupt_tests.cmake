# --- Interrupted writes ("nothing lost") ---------------------------
# Included by tests/cli/CMakeLists.txt: ${data} and ${out} are defined there.
# Every command that writes a file is killed (SIGKILL) in the middle of the
# write and just before the rename, deterministically through the
# PROBECAL_TEST_STOP_MID_WRITE hook of io/atomic_file.h, and the target must
# then be absent or its complete previous version, with no temporary left
# behind (tools/interrupt_write.cc). The hook firing at all shows that the
# command writes through WriteFileAtomically. One test also kills a large
# write at eight delays without the hook. Each test has its own directory
# under ${out}/interrupt (emptied first): every new entry there is checked.
add_executable(interrupt_write tools/interrupt_write.cc)
set(int ${out}/interrupt)
add_test(NAME cli.interrupt_fresh_dir
  COMMAND ${CMAKE_COMMAND} -DDIR=${int}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/fresh_dir.cmake)
set_tests_properties(cli.interrupt_fresh_dir PROPERTIES
  LABELS cli FIXTURES_SETUP interrupt_dir)
# The calibration the apply, export and report cases read.
add_test(NAME cli.interrupt_calibration
  COMMAND probecal_cli calibrate ${data}/sample.csv --sphere-radius 25
          --json ${int}/cal.json)
set_tests_properties(cli.interrupt_calibration PROPERTIES LABELS cli
  FIXTURES_SETUP interrupt_cal FIXTURES_REQUIRED interrupt_dir)

# probecal_interrupt_test(NAME <name> MODE mid|synced|complete|delays
#   FILE <file name> [PREVIOUS <text>] [HOOK <pattern>] [UNCHANGED <file>...]
#   [ALLOW <prefix>...] [CAL] ARGS <probecal arguments; @DIR@ = the test's
#   directory>)
function(probecal_interrupt_test)
  cmake_parse_arguments(ARG "CAL" "NAME;MODE;FILE;PREVIOUS;HOOK"
    "UNCHANGED;ALLOW;ARGS" ${ARGN})
  set(dir ${int}/${ARG_NAME})
  set(opts)
  if(DEFINED ARG_PREVIOUS)
    list(APPEND opts --previous "${ARG_PREVIOUS}")
  endif()
  if(DEFINED ARG_HOOK)
    list(APPEND opts --hook "${ARG_HOOK}")
  endif()
  foreach(f IN LISTS ARG_UNCHANGED)
    list(APPEND opts --unchanged ${dir}/${f})
  endforeach()
  foreach(p IN LISTS ARG_ALLOW)
    list(APPEND opts --allow-leftover ${p})
  endforeach()
  string(REPLACE "@DIR@" "${dir}" args "${ARG_ARGS}")
  add_test(NAME cli.interrupt_${ARG_NAME}
    COMMAND interrupt_write ${ARG_MODE} ${dir}/${ARG_FILE} ${opts}
            -- $<TARGET_FILE:probecal_cli> ${args})
  set(fixtures interrupt_dir)
  if(ARG_CAL)
    list(APPEND fixtures interrupt_cal)
  endif()
  set_tests_properties(cli.interrupt_${ARG_NAME} PROPERTIES LABELS cli
    FIXTURES_REQUIRED "${fixtures}")
endfunction()

set(previous "previous version\n")
# simulate -o: 30,000 points (3 MB).
set(big_sim simulate --points-per-circle 5000 --depths 0.05,0.3)
probecal_interrupt_test(NAME simulate_mid MODE mid FILE big.csv
  PREVIOUS ${previous} ARGS ${big_sim} -o @DIR@/big.csv)
probecal_interrupt_test(NAME simulate_synced MODE synced FILE big.csv
  ARGS ${big_sim} -o @DIR@/big.csv)
probecal_interrupt_test(NAME simulate_complete MODE complete FILE big.csv
  PREVIOUS ${previous} ARGS ${big_sim} -o @DIR@/big.csv)
# simulate -o --truth: the truth JSON is staged (its own atomic write, to
# .pair.json.staged.<pid>.<n>), then the data set written, then the truth
# renamed into place. Killed while writing the data set: both files keep
# their previous version, but the complete staged truth stays behind
# (src/io/truth_json.cc names it; allowed here: the staged file is complete
# and named, so nothing is lost).
probecal_interrupt_test(NAME simulate_pair_data_mid MODE mid FILE pair.csv
  PREVIOUS ${previous} UNCHANGED pair.json ALLOW .pair.json.staged.
  ARGS ${big_sim} -o @DIR@/pair.csv --truth @DIR@/pair.json)
# Killed while staging the truth: nothing changes, nothing is left.
probecal_interrupt_test(NAME simulate_pair_truth_mid MODE mid FILE pair.json
  PREVIOUS ${previous} HOOK ".pair.json.staged*" UNCHANGED pair.csv
  ARGS ${big_sim} -o @DIR@/pair.csv --truth @DIR@/pair.json)
probecal_interrupt_test(NAME simulate_pair_truth_synced MODE synced
  FILE pair.json HOOK ".pair.json.staged*" UNCHANGED pair.csv
  ARGS ${big_sim} -o @DIR@/pair.csv --truth @DIR@/pair.json)
probecal_interrupt_test(NAME simulate_pair_truth_complete MODE complete
  FILE pair.json PREVIOUS ${previous} HOOK ".pair.json.staged*"
  ARGS ${big_sim} -o @DIR@/pair.csv --truth @DIR@/pair.json)

# calibrate --json and --report.
set(calibrate calibrate ${data}/sample.csv --sphere-radius 25)
probecal_interrupt_test(NAME calibrate_json_mid MODE mid FILE cal.json
  PREVIOUS ${previous} ARGS ${calibrate} --json @DIR@/cal.json)
probecal_interrupt_test(NAME calibrate_json_synced MODE synced FILE cal.json
  ARGS ${calibrate} --json @DIR@/cal.json)
probecal_interrupt_test(NAME calibrate_report_mid MODE mid FILE report.svg
  PREVIOUS ${previous} ARGS ${calibrate} --report @DIR@/report.svg)
probecal_interrupt_test(NAME calibrate_report_synced MODE synced
  FILE report.svg ARGS ${calibrate} --report @DIR@/report.svg)

# apply, export, report, fit-sphere.
probecal_interrupt_test(NAME apply_mid MODE mid FILE tips.csv CAL
  PREVIOUS ${previous}
  ARGS apply ${int}/cal.json ${data}/sample.csv -o @DIR@/tips.csv)
probecal_interrupt_test(NAME apply_synced MODE synced FILE tips.csv CAL
  ARGS apply ${int}/cal.json ${data}/sample.csv -o @DIR@/tips.csv)
probecal_interrupt_test(NAME apply_complete MODE complete FILE tips.csv CAL
  PREVIOUS ${previous}
  ARGS apply ${int}/cal.json ${data}/sample.csv -o @DIR@/tips.csv)
probecal_interrupt_test(NAME export_mid MODE mid FILE probe_cal.h CAL
  PREVIOUS ${previous}
  ARGS export ${int}/cal.json --format c-header -o @DIR@/probe_cal.h)
probecal_interrupt_test(NAME export_synced MODE synced FILE probe_cal.h CAL
  ARGS export ${int}/cal.json --format c-header -o @DIR@/probe_cal.h)
probecal_interrupt_test(NAME report_mid MODE mid FILE report.svg CAL
  PREVIOUS ${previous}
  ARGS report ${int}/cal.json ${data}/sample.csv -o @DIR@/report.svg)
probecal_interrupt_test(NAME report_synced MODE synced FILE report.svg CAL
  ARGS report ${int}/cal.json ${data}/sample.csv -o @DIR@/report.svg)
set(sphere ${CMAKE_CURRENT_SOURCE_DIR}/points/sphere_r5.csv)
probecal_interrupt_test(NAME fit_sphere_mid MODE mid FILE fit.json
  PREVIOUS ${previous} ARGS fit-sphere ${sphere} --json @DIR@/fit.json)
probecal_interrupt_test(NAME fit_sphere_synced MODE synced FILE fit.json
  ARGS fit-sphere ${sphere} --json @DIR@/fit.json)

# Without the hook: a 20 MB data set killed at eight points of its run. The
# named temporary exists only between two system calls (atomic_file.h), so
# a kill may, very rarely, catch it: allowed, and reported.
probecal_interrupt_test(NAME simulate_delays MODE delays FILE big.csv
  PREVIOUS ${previous} ALLOW .big.csv.probecal-tmp.
  ARGS simulate --points-per-circle 30000 --depths 0.05,0.3 -o @DIR@/big.csv)
