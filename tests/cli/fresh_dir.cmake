# Empties (or creates) a directory: cmake -DDIR=path -P fresh_dir.cmake
file(REMOVE_RECURSE "${DIR}")
file(MAKE_DIRECTORY "${DIR}")
