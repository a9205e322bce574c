# Measurements, built by the `bench` preset and never run by ctest:
#   cmake --preset bench && cmake --build --preset bench
# solver_study: the paper's claims about the progressive driver and the hybrid
# solver, measured (docs/solvers.md).
add_executable(solver_study solver_study.cc)
target_link_libraries(solver_study PRIVATE probecal::probecal)
