# The probecal command-line tool: one file per subcommand, no maths here.
add_executable(probecal_cli
  main.cc
  inspect.cc
  calibrate.cc
  simulate.cc
  design.cc
  apply.cc
  export.cc
  report.cc
  fit_sphere.cc
)
set_target_properties(probecal_cli PROPERTIES OUTPUT_NAME probecal)
target_link_libraries(probecal_cli PRIVATE probecal::probecal CLI11::CLI11)
target_compile_options(probecal_cli PRIVATE
  $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic>)
