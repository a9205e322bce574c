# --- simulate ----------------------------------------------------------------
# Included by tests/cli/CMakeLists.txt: probecal_cli_test, ${data}, ${bad} and
# ${out} are defined there. Outputs go to ${out}/sim, emptied first, so that a
# file left by an earlier run can neither satisfy nor fail a test.
set(sim ${out}/sim)
add_test(NAME cli.simulate_fresh_dir
  COMMAND ${CMAKE_COMMAND} -DDIR=${sim}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/fresh_dir.cmake)
set_tests_properties(cli.simulate_fresh_dir PROPERTIES
  LABELS cli FIXTURES_SETUP sim_dir)

# probecal_sim_requires(<test> <fixture>...): the test reads their files;
# probecal_sim_provides(<test> <fixture>): the test writes them (into ${sim}).
function(probecal_sim_requires test)
  set_tests_properties(cli.${test} PROPERTIES FIXTURES_REQUIRED "${ARGN}")
endfunction()
function(probecal_sim_provides test fixture)
  set_tests_properties(cli.${test} PROPERTIES
    FIXTURES_SETUP ${fixture} FIXTURES_REQUIRED sim_dir)
endfunction()

probecal_cli_test(NAME simulate_help CODE 0 ARGS simulate --help
  STDOUT "--experiment.*--noise.*--quadratic.*--head-angles.*--matrices.*--tip-radii.*--compliance.*--lobing-order.*Examples:")

# The paper's four data sets (docs/method.md M8), positioning reading: 384 points
# on three great circles, checked by inspect; the truth JSON has every key.
foreach(exp 1 2 3 4)
  probecal_cli_test(NAME simulate_exp${exp} CODE 0
    ARGS simulate --experiment ${exp} -o ${sim}/exp${exp}.csv
         --truth ${sim}/exp${exp}.json
    STDOUT "384 points, 3 groups, 1 orientations \\(experiment ${exp}, positioning reading, seed 1\\)")
  probecal_sim_provides(simulate_exp${exp} sim_exp${exp})
  probecal_cli_test(NAME simulate_exp${exp}_inspect CODE 0
    ARGS inspect ${sim}/exp${exp}.csv
    STDOUT "points +384.*groups +3 .*orientations +1 ")
  probecal_sim_requires(simulate_exp${exp}_inspect sim_exp${exp})
endforeach()
# Positioning error only in 1-3: exactly consistent; 4 has form error.
foreach(exp 1 2 3 4)
  if(exp EQUAL 4)
    set(consistent OFF)
  else()
    set(consistent ON)
  endif()
  add_test(NAME cli.simulate_exp${exp}_truth_keys
    COMMAND ${CMAKE_COMMAND} -DJSON=${sim}/exp${exp}.json -DEXPECT_SEED=1
            -DEXPECT_CONSISTENT=${consistent}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/check_truth_json.cmake)
  set_tests_properties(cli.simulate_exp${exp}_truth_keys PROPERTIES
    LABELS cli FIXTURES_REQUIRED sim_exp${exp})
endforeach()

# Same seed, same bytes; another reading or another seed, other data.
foreach(run a b)
  probecal_cli_test(NAME simulate_seed7_${run} CODE 0
    ARGS simulate --experiment 3 --seed 7 -o ${sim}/seed7_${run}.csv
         --truth ${sim}/seed7_${run}.json
    STDOUT "384 points.*seed 7\\)")
  probecal_sim_provides(simulate_seed7_${run} sim_seed7_${run})
endforeach()
probecal_cli_test(NAME simulate_seed7_noise CODE 0
  ARGS simulate --experiment 3 --noise --seed 7 -o ${sim}/seed7_noise.csv
  STDOUT "384 points.*experiment 3, measurement-noise reading, seed 7")
probecal_sim_provides(simulate_seed7_noise sim_seed7_noise)
probecal_cli_test(NAME simulate_seed8 CODE 0
  ARGS simulate --experiment 3 --seed 8 -o ${sim}/seed8.csv)
probecal_sim_provides(simulate_seed8 sim_seed8)

add_test(NAME cli.simulate_same_seed_same_csv
  COMMAND ${CMAKE_COMMAND} -E compare_files ${sim}/seed7_a.csv ${sim}/seed7_b.csv)
add_test(NAME cli.simulate_same_seed_same_truth
  COMMAND ${CMAKE_COMMAND} -E compare_files ${sim}/seed7_a.json ${sim}/seed7_b.json)
foreach(test simulate_same_seed_same_csv simulate_same_seed_same_truth)
  set_tests_properties(cli.${test} PROPERTIES LABELS cli
    FIXTURES_REQUIRED "sim_seed7_a;sim_seed7_b")
endforeach()
add_test(NAME cli.simulate_noise_reading_differs
  COMMAND ${CMAKE_COMMAND} -DA=${sim}/seed7_a.csv -DB=${sim}/seed7_noise.csv
          -DEXPECT=different -P ${CMAKE_CURRENT_SOURCE_DIR}/compare_outputs.cmake)
set_tests_properties(cli.simulate_noise_reading_differs PROPERTIES LABELS cli
  FIXTURES_REQUIRED "sim_seed7_a;sim_seed7_noise")
add_test(NAME cli.simulate_other_seed_differs
  COMMAND ${CMAKE_COMMAND} -DA=${sim}/seed7_a.csv -DB=${sim}/seed8.csv
          -DEXPECT=different -P ${CMAKE_CURRENT_SOURCE_DIR}/compare_outputs.cmake)
set_tests_properties(cli.simulate_other_seed_differs PROPERTIES LABELS cli
  FIXTURES_REQUIRED "sim_seed7_a;sim_seed8")
# Experiment 1 has no error: both readings give the same data.
probecal_cli_test(NAME simulate_exp1_noise CODE 0
  ARGS simulate --experiment 1 --noise -o ${sim}/exp1_noise.csv)
probecal_sim_provides(simulate_exp1_noise sim_exp1_noise)
add_test(NAME cli.simulate_exp1_readings_agree
  COMMAND ${CMAKE_COMMAND} -DA=${sim}/exp1.csv -DB=${sim}/exp1_noise.csv
          -DEXPECT=same -P ${CMAKE_CURRENT_SOURCE_DIR}/compare_outputs.cmake)
set_tests_properties(cli.simulate_exp1_readings_agree PROPERTIES LABELS cli
  FIXTURES_REQUIRED "sim_exp1;sim_exp1_noise")

# One's own plan that determines everything (docs/physics.md P1): latitude
# circles, two depths, friction 0.2, a stem, three head orientations (the
# ';' of --offsets cannot travel through probecal_cli_test's argument list,
# hence add_test and $<SEMICOLON>), positioning error and 0.1 um scale
# noise. It calibrates with --strict.
add_test(NAME cli.simulate_own_plan
  COMMAND probecal_cli simulate -o ${sim}/own.csv --truth ${sim}/own.json
          --points-per-circle 36 --latitudes 30,60 --depths 0.05,0.3
          --friction 0.2 --stem-half-angle 30 --offsets "10,0,5$<SEMICOLON>-20,3,1"
          --path-sigma 0.01 --touch-sigma 0.002 --scale-noise 0.0001 --seed 3)
set_tests_properties(cli.simulate_own_plan PROPERTIES LABELS cli
  PASS_REGULAR_EXPRESSION "1014 points, 30 groups, 3 orientations \\(own set-up, seed 3\\)")
probecal_sim_provides(simulate_own_plan sim_own)
probecal_cli_test(NAME simulate_own_plan_calibrates CODE 0
  ARGS calibrate ${sim}/own.csv --sphere-radius 25 --strict
       --json ${sim}/own_cal.json
  STDOUT "offset 2 .*determined +yes")
probecal_sim_requires(simulate_own_plan_calibrates sim_own)
add_test(NAME cli.simulate_own_plan_truth_keys
  COMMAND ${CMAKE_COMMAND} -DJSON=${sim}/own.json -DEXPECT_SEED=3
          -DEXPECT_CONSISTENT=OFF
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_truth_json.cmake)
set_tests_properties(cli.simulate_own_plan_truth_keys PROPERTIES
  LABELS cli FIXTURES_REQUIRED sim_own)
# Stiffness anisotropy alone (no friction, every compliance different) makes
# the rigid model's orientation observable from exactly consistent data.
probecal_cli_test(NAME simulate_anisotropic CODE 0
  ARGS simulate -o ${sim}/anisotropic.csv --points-per-circle 36
       --latitudes 30,60 --depths 0.05,0.3 --compliance 1,0.8,0.6
       --path-sigma 0.01 --touch-sigma 0.002 --seed 4
  STDOUT "360 points, 10 groups, 1 orientations")
probecal_sim_provides(simulate_anisotropic sim_anisotropic)
probecal_cli_test(NAME simulate_anisotropic_calibrates CODE 0
  ARGS calibrate ${sim}/anisotropic.csv --sphere-radius 25 --model rigid
       --strict
  STDOUT "determined +yes")
probecal_sim_requires(simulate_anisotropic_calibrates sim_anisotropic)

# A model that does not fit (docs/adequacy.md): a sphere lobed by 1 um
# (third order) against 0.3 um scale noise leaves smooth arcs along every
# circle; everything is determined, yet --strict exits 4 and names the
# serial-correlation check. The same scan's noise, stated as half of what it
# is, fails the noise check.
probecal_cli_test(NAME simulate_lobed CODE 0
  ARGS simulate -o ${sim}/lobed.csv --latitudes 30,60 --depths 0.05,0.3
       --friction 0.2 --scale-noise 0.0003 --lobing-amplitude 0.001 --seed 3
  STDOUT "points")
probecal_sim_provides(simulate_lobed sim_lobed)
probecal_cli_test(NAME simulate_lobed_does_not_fit CODE 4
  ARGS calibrate ${sim}/lobed.csv --sphere-radius 25 --strict
       --json ${sim}/lobed_cal.json
  STDOUT "model does not fit these data.*serial_correlation.*determined +yes"
  STDERR "--strict: the model does not fit")
probecal_sim_requires(simulate_lobed_does_not_fit sim_lobed)
probecal_cli_test(NAME simulate_lobed_noise_understated CODE 4
  ARGS calibrate ${sim}/lobed.csv --sphere-radius 25 --strict
       --scale-noise 0.00015
  STDOUT "noise +p .*exceed the expected noise")
probecal_sim_requires(simulate_lobed_noise_understated sim_lobed)

# Bad usage and bad settings: exit 2, the option named, no file written.
# probecal_sim_rejects(<name> <stderr regex> <args...>)
function(probecal_sim_rejects name stderr)
  set(file ${sim}/rejected_${name}.csv)
  probecal_cli_test(NAME simulate_rejects_${name} CODE 2
    ARGS simulate -o ${file} ${ARGN} STDERR "${stderr}" NO_FILE ${file})
  set_tests_properties(cli.simulate_rejects_${name} PROPERTIES
    FIXTURES_REQUIRED sim_dir)
endfunction()
probecal_sim_rejects(experiment_range "--experiment" --experiment 5)
probecal_sim_rejects(experiment_and_own "--experiment 2 .*--friction"
  --experiment 2 --friction 0.2)
probecal_sim_rejects(noise_without_experiment "--noise.*needs" --noise)
probecal_sim_rejects(seed_negative "--seed" --seed -3)
probecal_sim_rejects(sphere_radius "--sphere-radius: expected a number > 0"
  --sphere-radius 0)
probecal_sim_rejects(sphere_center "--sphere-center: expected 3 numbers"
  --sphere-center 1,2)
probecal_sim_rejects(matrix_text "--matrix: expected ',' after entry 2"
  --matrix 1,0)
probecal_sim_rejects(matrix_singular "--matrix: .*invertible"
  --matrix 1,0,0,0,1,0,1,0,0)
probecal_sim_rejects(offsets "--offsets: offset 1 .*expected 3 numbers"
  --offsets 4,5)
probecal_sim_rejects(points_per_circle "--points-per-circle"
  --points-per-circle 0)
probecal_sim_rejects(no_circle "--no-great-circles, --latitudes"
  --no-great-circles)
probecal_sim_rejects(latitude "--latitudes: .*\\(-90, 90\\)" --latitudes 30,90)
probecal_sim_rejects(depths_text "--depths: expected a finite number at column 6"
  --depths 0.05,,0.3)
probecal_sim_rejects(depth_beyond_tip "--tip-radius, --depths: .*not below"
  --depths 0.05,6)
probecal_sim_rejects(friction "--friction" --friction 1.5)
probecal_sim_rejects(stem_direction "--stem-direction" --stem-direction 0,0,0)
probecal_sim_rejects(stem_angle "--stem-half-angle" --stem-half-angle 90)
probecal_sim_rejects(compliance "--compliance: .*> 0" --compliance 1,1,0)
probecal_sim_rejects(compliance_tilt "--friction, --compliance: .*off the surface normal"
  --compliance 1,1,0.02 --friction 1)
probecal_sim_rejects(touch_sigma "--depths, --touch-sigma" --touch-sigma 0.01)
probecal_sim_rejects(form_error "--form-error" --form-error 4)
probecal_sim_rejects(scale_noise "--scale-noise: expected a number >= 0"
  --scale-noise -1)
probecal_sim_rejects(lobing_order "--lobing-order" --lobing-order 0)
probecal_sim_rejects(stem_blocks_all "--stem-half-angle.*every point"
  --no-great-circles --latitudes -60 --stem-half-angle 45)
probecal_sim_rejects(quadratic_count "--quadratic: expected 18 numbers, got 2"
  --quadratic 0.01,0)
probecal_sim_rejects(quadratic_too_large "--quadratic: .*quadratic terms too large"
  --depths 0.5 --quadratic 100,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0)
probecal_sim_rejects(tip_radii_count "--tip-radii: give one per orientation \\(1: "
  --tip-radii 1,2)
probecal_sim_rejects(head_angles_pair "--head-angles: angle pair 1 .*expected 2 numbers"
  --head-angles 30)
probecal_sim_rejects(matrices_and_head_angles "--matrices: give either --head-angles"
  --head-angles 0,0 --matrices 1,0,0,0,1,0,0,0,1)
# A non-linear probe at three depths with its own tip radius, on a head turned
# by 30 deg about Z: format_version 2 truth with Q turned with the head
# (Q[0][0] = 0.01 cos 30 deg, as written to 17 digits).
probecal_cli_test(NAME simulate_quadratic CODE 0
  ARGS simulate -o ${sim}/quadratic.csv --truth ${sim}/quadratic.json
       --depths 0.1,0.3,0.5 --tip-radii 3 --head-angles 0,30
       --quadratic 0.01,0,0,0,0,0,0,0.01,0,0,0,0,0,0,0.01,0,0,0
  STDOUT "1152 points, 9 groups, 1 orientations")
probecal_sim_provides(simulate_quadratic sim_quadratic)
# A stylus of its own matrix and ball (--matrices replaces --matrix): the
# truth's top-level keys are orientation 0's.
probecal_cli_test(NAME simulate_matrices CODE 0
  ARGS simulate -o ${sim}/matrices.csv --truth ${sim}/matrices.json
       --matrices 1.02,0,0,0,0.98,0,0,0,1 --tip-radii 1.5 --depths 0.05,0.3
  STDOUT "768 points, 6 groups, 1 orientations")
probecal_sim_provides(simulate_matrices sim_matrices)
probecal_cli_test(NAME simulate_matrices_calibrate CODE 0
  ARGS calibrate ${sim}/matrices.csv --sphere-radius 25
  STDOUT "tip radius +1.50000")
probecal_sim_requires(simulate_matrices_calibrate sim_matrices)
add_test(NAME cli.simulate_quadratic_truth_keys
  COMMAND ${CMAKE_COMMAND} -DJSON=${sim}/quadratic.json
          -DEXPECT_QUADRATIC_00=0.0086602540378443865
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_truth_json.cmake)
set_tests_properties(cli.simulate_quadratic_truth_keys PROPERTIES
  LABELS cli FIXTURES_REQUIRED sim_quadratic)
probecal_cli_test(NAME simulate_rejects_missing_output CODE 2
  ARGS simulate --experiment 1 STDERR "--output is required")

# Unwritable outputs: neither file is left behind.
probecal_cli_test(NAME simulate_output_unwritable CODE 2
  ARGS simulate -o ${sim}/no_such_dir/data.csv --truth ${sim}/unwritable.json
  STDERR "no_such_dir" NO_FILE ${sim}/unwritable.json)
probecal_cli_test(NAME simulate_truth_unwritable CODE 2
  ARGS simulate -o ${sim}/orphan.csv --truth ${sim}/no_such_dir/truth.json
  STDERR "no_such_dir" NO_FILE ${sim}/orphan.csv)
probecal_cli_test(NAME simulate_same_output_twice CODE 2
  ARGS simulate -o ${sim}/twice.csv --truth ${sim}/twice.csv
  STDERR "same file" NO_FILE ${sim}/twice.csv)
set_tests_properties(cli.simulate_output_unwritable cli.simulate_truth_unwritable
  cli.simulate_same_output_twice PROPERTIES FIXTURES_REQUIRED sim_dir)
