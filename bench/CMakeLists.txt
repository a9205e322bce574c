# Measurements, built by the `bench` preset and never run by ctest:
#   cmake --preset bench && cmake --build --preset bench
#   bench/run_benchmarks          (builds, runs everything, prints the table)
# solver_study: the paper's claims about the progressive driver and the hybrid
# solver, measured (docs/solvers.md).
add_executable(solver_study solver_study.cc)
target_link_libraries(solver_study PRIVATE probecal::probecal)

# probecal_bench: the Google Benchmark suite of the performance targets
# (docs/performance.md).
find_package(benchmark REQUIRED)
add_executable(probecal_bench probecal_bench.cc)
target_link_libraries(probecal_bench PRIVATE probecal::probecal
  benchmark::benchmark)
target_compile_options(probecal_bench PRIVATE
  $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
# The whole-process case runs the built command-line tool.
if(TARGET probecal_cli)
  target_compile_definitions(probecal_bench PRIVATE
    PROBECAL_CLI_PATH="$<TARGET_FILE:probecal_cli>")
  add_dependencies(probecal_bench probecal_cli)
endif()
