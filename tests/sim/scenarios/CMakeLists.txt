# ltp-sim's scenarios with short durations, asserting what each figure is about, and the
# command line's errors.
ltp_add_gtest(sim_scenarios_test
  SOURCES scenarios_test.cpp
  LIBS ltp_sim_scenarios
  LABELS "sim;scenarios")
ltp_test_paths(sim_scenarios_test PROGRAM ltp-sim OUT_DIR ${CMAKE_CURRENT_BINARY_DIR}/out)

ltp_add_gtest(sim_estimate_quality_test
  SOURCES estimate_quality_test.cpp
  LIBS ltp_sim_scenarios
  LABELS "sim;scenarios")
