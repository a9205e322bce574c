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
# Does the model fit? The adequacy checks' false-alarm rate and power.
probecal_add_gtest(NAME adequacy_sim_test SOURCES adequacy_test.cc
  LABELS sim LIBS probecal::probecal)
# The sds reported under a robust loss and with outliers excluded against
# the scatter over seeds.
probecal_add_gtest(NAME robust_covariance_test SOURCES robust_covariance_test.cc
  LABELS sim LIBS probecal::probecal)
# Errors in variables: probe noise on a large plan, plain and noise-weighted.
probecal_add_gtest(NAME errors_in_variables_test
  SOURCES errors_in_variables_test.cc LABELS sim LIBS probecal::probecal)
