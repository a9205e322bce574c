# Writes data/sample.csv with a comment and a blank line in front and its
# 10th point (line 11, line 13 in the copy) moved 30 um outwards along the
# sphere's normal, so that it is the one outlier and the comment lines make
# its line number differ from its index:
#   cmake -DIN=<sample.csv> -DOUT=<copy.csv> -P write_outlier_dataset.cmake
file(READ "${IN}" doc)
set(old "312.50006735779874,-128.8470589104808,-383.33285919574894,")
set(new "312.500067431414,-128.8258534678869,-383.31163823431,")
string(FIND "${doc}" "${old}" at)
if(at EQUAL -1)
  message(FATAL_ERROR "${IN}: the 10th point is not the one expected")
endif()
string(REPLACE "${old}" "${new}" doc "${doc}")
file(WRITE "${OUT}" "# sample.csv, one point moved 30 um outwards\n\n${doc}")
