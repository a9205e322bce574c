# Included by tests/cli/CMakeLists.txt after simulate_tests.cmake (${sim},
# probecal_sim_requires and the sim_own fixture: three head orientations).
# The orientation models, the quadratic model and --model auto end to end.
probecal_cli_test(NAME calibrate_bad_orientations CODE 2
  ARGS calibrate ${data}/sample.csv --sphere-radius 25 --orientations head
  STDERR "--orientations: head not in \\{offset,frame,tip\\}")

# One orientation: rigid, linear and quadratic are the candidates.
probecal_cli_test(NAME calibrate_auto_sample CODE 0
  ARGS calibrate ${data}/sample.csv --sphere-radius 25 --model auto
       --json ${out}/auto_cal.json
  STDOUT "model selection  least BIC.*\\* [a-z]+/offset")
add_test(NAME cli.calibrate_auto_sample_json
  COMMAND ${CMAKE_COMMAND} -DJSON=${out}/auto_cal.json
          -DEXPECT_MODEL_SELECTION=3 -DEXPECT_ORIENTATION_MODEL=offset
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_calibration_json.cmake)
set_tests_properties(cli.calibrate_auto_sample_json PROPERTIES LABELS cli
  DEPENDS cli.calibrate_auto_sample)

# Three orientations of one frame (the simulator's head translates only):
# offset, frame and tip for each frame model, and offset is chosen.
probecal_cli_test(NAME calibrate_auto_orientations CODE 0
  ARGS calibrate ${sim}/own.csv --sphere-radius 25 --model auto
       --json ${sim}/own_auto.json
  STDOUT "\\* [a-z]+/offset")
probecal_sim_requires(calibrate_auto_orientations sim_own)
add_test(NAME cli.calibrate_auto_orientations_json
  COMMAND ${CMAKE_COMMAND} -DJSON=${sim}/own_auto.json
          -DEXPECT_MODEL_SELECTION=9 -DEXPECT_ORIENTATION_MODEL=offset
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_calibration_json.cmake)
set_tests_properties(cli.calibrate_auto_orientations_json PROPERTIES
  LABELS cli DEPENDS cli.calibrate_auto_orientations)

# A frame per orientation: each orientation's matrix in the report and the
# JSON, which `report` reads back.
probecal_cli_test(NAME calibrate_frame_per_orientation CODE 0
  ARGS calibrate ${sim}/own.csv --sphere-radius 25 --orientations frame
       --json ${sim}/own_frame.json
  STDOUT "orientations +frame: each its own frame.*orientation 2\n  matrix A")
probecal_sim_requires(calibrate_frame_per_orientation sim_own)
add_test(NAME cli.calibrate_frame_per_orientation_json
  COMMAND ${CMAKE_COMMAND} -DJSON=${sim}/own_frame.json
          -DEXPECT_ORIENTATION_MODEL=frame
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_calibration_json.cmake)
set_tests_properties(cli.calibrate_frame_per_orientation_json PROPERTIES
  LABELS cli DEPENDS cli.calibrate_frame_per_orientation)
probecal_cli_test(NAME report_frame_per_orientation CODE 0
  ARGS report ${sim}/own_frame.json ${sim}/own.csv -o ${sim}/own_frame.svg)
set_tests_properties(cli.report_frame_per_orientation PROPERTIES
  DEPENDS cli.calibrate_frame_per_orientation)
probecal_sim_requires(report_frame_per_orientation sim_own)
