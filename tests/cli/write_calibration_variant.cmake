# Writes a variant of a calibration fixture, so that a CLI test's input
# states only how it differs from a good calibration:
#   cmake -DIN=<good.json> -DOUT=<variant.json> -DEDITS=<edit>[~<edit>...]
#         -P write_calibration_variant.cmake
# Each edit is a string(JSON) mode with its arguments, joined by '|' (a ';'
# would split the command line): "SET|tip_radius|-2.5",
# "SET|sphere_center|1|null", "REMOVE|matrix|2". "TRUNCATE|<bytes>", alone,
# keeps the first <bytes> bytes of the text as they are (a file cut off).
# A JSON edit writes the document in CMake's layout; the reader does not
# care.
file(READ "${IN}" doc)
string(REPLACE "~" ";" edits "${EDITS}")
foreach(edit IN LISTS edits)
  string(REPLACE "|" ";" args "${edit}")
  list(POP_FRONT args mode)
  if(mode STREQUAL "TRUNCATE")
    string(SUBSTRING "${doc}" 0 ${args} doc)
  else()
    string(JSON doc ${mode} "${doc}" ${args})
  endif()
endforeach()
file(WRITE "${OUT}" "${doc}")
