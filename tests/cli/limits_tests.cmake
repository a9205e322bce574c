# --- Resource limits -----------------------------------------------------------
# Included by tests/cli/CMakeLists.txt: probecal_cli_test, ${data} and ${out}
# are defined there.
#
# A file of more points than --max-points (default 5,000,000, kDefaultMaxPoints
# in probecal/io/csv.h) is refused at the row past the limit, with exit 2, a
# message naming file:line:column, the limit and the option, and in bounded
# memory: the file is read in pieces, never whole.
set(limits_tools ${CMAKE_CURRENT_SOURCE_DIR}/tools)
set(limits_out ${out}/limits)

# peak_rss MAX_MIB PROGRAM ARGS...: exit code of PROGRAM, or 125 if its peak
# resident memory passed MAX_MIB.
add_executable(peak_rss tools/peak_rss.cc)

# Ten million points (120 MB, 12-byte rows), written at test time and removed
# after: twice the default limit.
set(many_points ${limits_out}/ten_million_points.csv)
add_test(NAME cli.limits_write_many_points
  COMMAND ${CMAKE_COMMAND} -DOUT=${many_points} -DPOINTS=10000000
          -P ${limits_tools}/write_many_points.cmake)
add_test(NAME cli.limits_remove_many_points
  COMMAND ${CMAKE_COMMAND} -E rm -f ${many_points})
set_tests_properties(cli.limits_write_many_points PROPERTIES
  LABELS cli FIXTURES_SETUP many_points)
set_tests_properties(cli.limits_remove_many_points PROPERTIES
  LABELS cli FIXTURES_CLEANUP many_points)

# Peak memory allowed for refusing the file: the dataset up to the limit,
# 5e6 points x 56 B = 267 MiB, plus the 2 MiB read buffer and the program
# (~10 MiB; ~50 MiB more under AddressSanitizer). Reading the file whole
# (114 MiB) and its 10^7 points (534 MiB) would take 650 MiB: 400 tells the
# two apart with room on both sides.
set(limits_max_rss_mib 400)
# The 5,000,001st data row is on line 5,000,002 (line 1 is the header).
set(limits_refusal
  "ten_million_points.csv:5000002:1: more than 5000000 points .*--max-points N")
foreach(command inspect calibrate)
  set(extra)
  if(command STREQUAL "calibrate")
    set(extra --sphere-radius 25)
  endif()
  string(REPLACE ";" "|" args
    "${limits_max_rss_mib};$<TARGET_FILE:probecal_cli>;${command};${many_points};${extra}")
  add_test(NAME cli.limits_${command}_ten_million_points
    COMMAND ${CMAKE_COMMAND} "-DPROGRAM=$<TARGET_FILE:peak_rss>"
            "-DARGS=${args}" -DEXPECT_CODE=2
            "-DEXPECT_STDERR=${limits_refusal}"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_exit.cmake)
  set_tests_properties(cli.limits_${command}_ten_million_points PROPERTIES
    LABELS cli FIXTURES_REQUIRED many_points)
endforeach()

# A small --max-points on small files, each reader. data/sample.csv has 626
# points, its header on line 1.
probecal_cli_test(NAME limits_inspect_max_points CODE 2
  ARGS inspect ${data}/sample.csv --max-points 100
  STDERR "sample.csv:102:1: more than 100 points .*raise it with --max-points N")
probecal_cli_test(NAME limits_inspect_exactly_max_points CODE 0
  ARGS inspect ${data}/sample.csv --max-points 626 STDOUT "points +626")
probecal_cli_test(NAME limits_calibrate_max_points CODE 2
  ARGS calibrate ${data}/sample.csv --sphere-radius 25 --max-points 625
       --json ${limits_out}/no.json
  STDERR "sample.csv:627:1: more than 625 points" NO_FILE ${limits_out}/no.json)
probecal_cli_test(NAME limits_report_max_points CODE 2
  ARGS report ${CMAKE_CURRENT_SOURCE_DIR}/apply/rot90_cal.json
       ${data}/sample.csv --max-points 10 -o ${limits_out}/no.svg
  STDERR "sample.csv:12:1: more than 10 points" NO_FILE ${limits_out}/no.svg)
# tiny.csv: a comment, the header, rows on lines 3, 4, 6 and 7.
probecal_cli_test(NAME limits_apply_max_points CODE 2
  ARGS apply ${CMAKE_CURRENT_SOURCE_DIR}/apply/rot90_cal.json
       ${CMAKE_CURRENT_SOURCE_DIR}/apply/tiny.csv --max-points 2
       -o ${limits_out}/no.csv
  STDERR "tiny.csv:6:1: more than 2 points" NO_FILE ${limits_out}/no.csv)
# sphere_r5.csv: a comment, the header, 14 points from line 3 on.
probecal_cli_test(NAME limits_fit_sphere_max_points CODE 2
  ARGS fit-sphere ${CMAKE_CURRENT_SOURCE_DIR}/points/sphere_r5.csv
       --max-points 3
  STDERR "sphere_r5.csv:6:1: more than 3 points")
probecal_cli_test(NAME limits_fit_sphere_exactly_max_points CODE 0
  ARGS fit-sphere ${CMAKE_CURRENT_SOURCE_DIR}/points/sphere_r5.csv
       --max-points 14
  STDOUT "count +14")
# The option's own values.
probecal_cli_test(NAME limits_max_points_zero CODE 2
  ARGS inspect ${data}/sample.csv --max-points 0 STDERR "--max-points")
probecal_cli_test(NAME limits_max_points_negative CODE 2
  ARGS inspect ${data}/sample.csv --max-points -5 STDERR "--max-points")
probecal_cli_test(NAME limits_max_points_not_a_number CODE 2
  ARGS calibrate ${data}/sample.csv --sphere-radius 25 --max-points lots
  STDERR "--max-points")
probecal_cli_test(NAME limits_max_points_in_help CODE 0
  ARGS apply --help STDOUT "--max-points N.*5000000")
