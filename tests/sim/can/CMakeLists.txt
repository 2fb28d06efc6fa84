# Tests of the timed virtual CAN bus (sim/can).
ltp_add_gtest(sim_can_test
  SOURCES bus_timing_test.cpp bus_fault_test.cpp
  LIBS ltp_sim_can
  LABELS "sim;can"
  TIMEOUT 60)
