# Writes two files that cannot be a probe's scan, from a good one:
#   cmake -DIN=<scan.csv> -DOUT_DIR=<dir> -P write_implausible_data.cmake
# <dir>/micrometres.csv: every s and p value times 1000 (an exponent of 3
# more, exactly: the digits are kept); <dir>/swapped.csv: the header names
# sx, sy, sz and px, py, pz exchanged (the reader goes by the header).
file(STRINGS "${IN}" lines)
list(POP_FRONT lines header)
set(micrometres "${header}\n")
foreach(line IN LISTS lines)
  string(REPLACE "," ";" fields "${line}")
  set(out)
  set(i 0)
  foreach(field IN LISTS fields)
    if(i LESS 6)
      if(field MATCHES "^(.*)[eE]([-+]?)0*([0-9]+)$")
        math(EXPR exponent "${CMAKE_MATCH_2}${CMAKE_MATCH_3} + 3")
        set(field "${CMAKE_MATCH_1}e${exponent}")
      else()
        set(field "${field}e3")
      endif()
    endif()
    list(APPEND out "${field}")
    math(EXPR i "${i} + 1")
  endforeach()
  string(REPLACE ";" "," out "${out}")
  string(APPEND micrometres "${out}\n")
endforeach()
file(WRITE "${OUT_DIR}/micrometres.csv" "${micrometres}")

string(REPLACE ";" "\n" body "${lines}")
string(REGEX REPLACE "(^|,)s([xyz])" "\\1tmp\\2" swapped "${header}")
string(REGEX REPLACE "(^|,)p([xyz])" "\\1s\\2" swapped "${swapped}")
string(REGEX REPLACE "(^|,)tmp([xyz])" "\\1p\\2" swapped "${swapped}")
file(WRITE "${OUT_DIR}/swapped.csv" "${swapped}\n${body}\n")
