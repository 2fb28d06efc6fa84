# Tests of the simulation plant (sim/plant), on analytic models written here.
ltp_add_gtest(sim_plant_test
  SOURCES friction_test.cpp motor_sensor_test.cpp hand_wall_test.cpp integration_test.cpp
          config_test.cpp
  LIBS ltp_sim_plant GTest::gmock
  LABELS "sim;plant")
target_compile_definitions(sim_plant_test PRIVATE
  LTP_PLANT_CONFIG_DIR="${PROJECT_SOURCE_DIR}/sim/plant/config")
