# --- design ------------------------------------------------------------------
# Included by tests/cli/CMakeLists.txt (probecal_cli_test is defined there).
probecal_cli_test(NAME design_help CODE 0 ARGS design --help
  STDOUT "--model.*--orientations.*--head-angles.*--tip-radii.*Examples:")
probecal_cli_test(NAME design_default CODE 0
  ARGS design --points 32 --friction 0.2
  STDOUT "model rigid.*\\| 0.05, 0.3 \\| 30, 60 \\| 0.2 \\| 320 \\| 7/7 ")
# A per-orientation plan (one orientation here: the test runner cannot pass a
# ';'; several are in tests/unit/design_study_test.cc): 9 matrix entries + tip
# radius + center = 13 unknowns.
probecal_cli_test(NAME design_head_frame CODE 0
  ARGS design --model linear --orientations frame --head-angles 0,0 --points 36
       --friction 0.2 --depths 0.05,0.3 --latitudes 30,60 --tip-radii 4
  STDOUT "model linear.*\\| 360 \\| 13/13 ")
probecal_cli_test(NAME design_quadratic CODE 0
  ARGS design --model quadratic --points 36 --friction 0.2
       --depths 0.1,0.3,0.5 --latitudes 30,60
  STDOUT "Q sd \\(1/mm\\).*\\| 540 \\| 31/31 ")
probecal_cli_test(NAME design_rejects_orientations CODE 2
  ARGS design --orientations frames STDERR "--orientations")
probecal_cli_test(NAME design_rejects_radii_without_tip_mode CODE 2
  ARGS design --tip-radii 1,2 STDERR "needs --orientations tip")
probecal_cli_test(NAME design_rejects_head_angles CODE 2
  ARGS design --head-angles 30 STDERR "--head-angles: angle pair 1")
probecal_cli_test(NAME design_rejects_count CODE 2
  ARGS design --head-angles 0,0 --tip-radii 1,2 --orientations tip
  STDERR "one per orientation each \\(1 angle pairs, 2 radii\\)")
