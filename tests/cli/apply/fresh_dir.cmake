# Empties (or creates) DIR: cmake -DDIR=path -P fresh_dir.cmake. Outputs of
# an earlier run can then neither satisfy nor fail a test.
file(REMOVE_RECURSE "${DIR}")
file(MAKE_DIRECTORY "${DIR}")
