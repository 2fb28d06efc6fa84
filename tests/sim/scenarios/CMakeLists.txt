# ltp-sim's scenarios with short durations, asserting what each figure is about, and the
# command line's errors.
ltp_add_gtest(sim_scenarios_test
  SOURCES scenarios_test.cpp
  LIBS ltp_sim_scenarios
  LABELS "sim;scenarios")
target_compile_definitions(sim_scenarios_test PRIVATE LTP_TEST_OUT_DIR="${CMAKE_CURRENT_BINARY_DIR}/out"
  LTP_SIM_EXE="$<TARGET_FILE:ltp-sim>")
add_dependencies(sim_scenarios_test ltp-sim)

ltp_add_gtest(sim_estimate_quality_test
  SOURCES estimate_quality_test.cpp
  LIBS ltp_sim_scenarios
  LABELS "sim;scenarios")
