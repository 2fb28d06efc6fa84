# Tests of the simulation plant (sim/plant), on analytic models written here.
ltp_add_gtest(sim_plant_test
  SOURCES friction_test.cpp motor_sensor_test.cpp hand_wall_test.cpp integration_test.cpp
          config_test.cpp
  LIBS ltp_sim_plant ltp_source_tree GTest::gmock
  LABELS "sim;plant")
