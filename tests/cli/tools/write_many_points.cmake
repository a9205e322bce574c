# Writes a dataset CSV of POINTS identical minimal rows (12 bytes each), to
# test the limits on big files without checking one into git.
#   cmake -DOUT=file.csv -DPOINTS=10000000 -P write_many_points.cmake
# A million rows a write: memory stays at 12 MB a block.
set(block 1000000)
file(WRITE "${OUT}" "sx,sy,sz,px,py,pz\n")
math(EXPR full "${POINTS} / ${block}")
math(EXPR rest "${POINTS} % ${block}")
if(full GREATER 0)
  string(REPEAT "1,2,3,0,0,0\n" ${block} rows)
  foreach(i RANGE 1 ${full})
    file(APPEND "${OUT}" "${rows}")
  endforeach()
endif()
if(rest GREATER 0)
  string(REPEAT "1,2,3,0,0,0\n" ${rest} rows)
  file(APPEND "${OUT}" "${rows}")
endif()
