# Checks an SVG report of `probecal report` / `calibrate --report`
# (include/probecal/io/svg_report.h) from outside, as a user's tools see it:
#   cmake -DSVG=file -DEXPECT_TRACES=n [-DEXPECT_UNDETERMINED=ON|OFF]
#         -P check_svg_report.cmake
# An SVG document, whole (ends with </svg>), self-contained (no links, no
# scripts, no external fonts), one trace per group; undetermined quantities
# red or no red at all. The unit test svg_report_test parses it as XML.
if(NOT EXISTS "${SVG}")
  message(FATAL_ERROR "no report ${SVG}")
endif()
file(READ "${SVG}" doc)
if(NOT doc MATCHES "^<\\?xml version=\"1.0\" encoding=\"UTF-8\"\\?>\n<svg xmlns=\"http://www.w3.org/2000/svg\"")
  message(FATAL_ERROR "${SVG} does not start as an SVG document")
endif()
if(NOT doc MATCHES "</svg>\n$")
  message(FATAL_ERROR "${SVG} is not whole: it does not end with </svg>")
endif()
foreach(forbidden "href" "<script" "<image" "<foreignObject" "@import"
                  "url(http" "font-face")
  string(FIND "${doc}" "${forbidden}" at)
  if(NOT at EQUAL -1)
    message(FATAL_ERROR "${SVG} is not self-contained: '${forbidden}' at ${at}")
  endif()
endforeach()
string(REGEX MATCHALL "class=\"trace\"" traces "${doc}")
list(LENGTH traces num_traces)
if(NOT num_traces EQUAL EXPECT_TRACES)
  message(FATAL_ERROR "${SVG}: ${num_traces} traces, expected ${EXPECT_TRACES}")
endif()
if(DEFINED EXPECT_UNDETERMINED)
  string(FIND "${doc}" "NOT DETERMINED" loud)
  string(FIND "${doc}" "fill=\"#c62828\"" red)
  if(EXPECT_UNDETERMINED AND (loud EQUAL -1 OR red EQUAL -1))
    message(FATAL_ERROR "${SVG}: undetermined quantities are not shown in red")
  endif()
  if(NOT EXPECT_UNDETERMINED AND NOT loud EQUAL -1)
    message(FATAL_ERROR "${SVG}: says NOT DETERMINED for a determined calibration")
  endif()
endif()
string(LENGTH "${doc}" size)
message("${SVG}: ${size} bytes, ${num_traces} traces")
