# The simulation suite (label `sim`): the paper's experiments and accuracy
# against the physical limit. `ctest -L sim` runs it alone.
probecal_add_gtest(NAME paper_experiments_test SOURCES paper_experiments_test.cc
  LABELS sim LIBS probecal::probecal)
probecal_add_gtest(NAME cramer_rao_test SOURCES cramer_rao_test.cc
  LABELS sim LIBS probecal::probecal)
probecal_add_gtest(NAME monte_carlo_test SOURCES monte_carlo_test.cc
  LABELS sim LIBS probecal::probecal)
# Numerical robustness: far spheres, radii, deflections, order.
probecal_add_gtest(NAME robustness_test SOURCES robustness_test.cc
  LABELS sim LIBS probecal::probecal)
# Errors in variables: probe noise on a large plan, plain and noise-weighted.
probecal_add_gtest(NAME errors_in_variables_test
  SOURCES errors_in_variables_test.cc LABELS sim LIBS probecal::probecal)
