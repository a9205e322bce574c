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
# Build speed only, set by the asan preset: PROBECAL_TEST_AND_APP_FLAGS (-O0;
# the tool's run time is the library's, which keeps the preset's level) and
# PROBECAL_APP_UNITY_BUILD, two batches of files, so that CLI11's templates
# are compiled twice rather than nine times (apply.cc and export.cc each have
# a file-local Fail(): different batches). Not in release: clang-tidy reads
# its compile_commands.json file by file.
separate_arguments(probecal_app_flags UNIX_COMMAND "${PROBECAL_TEST_AND_APP_FLAGS}")
target_compile_options(probecal_cli PRIVATE ${probecal_app_flags})
if(PROBECAL_APP_UNITY_BUILD)
  set_target_properties(probecal_cli PROPERTIES UNITY_BUILD ON
    UNITY_BUILD_MODE GROUP)
  set_source_files_properties(main.cc inspect.cc calibrate.cc simulate.cc
    apply.cc TARGET_DIRECTORY probecal_cli PROPERTIES UNITY_GROUP commands_a)
  set_source_files_properties(design.cc export.cc report.cc fit_sphere.cc
    TARGET_DIRECTORY probecal_cli PROPERTIES UNITY_GROUP commands_b)
endif()
