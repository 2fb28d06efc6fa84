# Tests of the firmware-in-the-loop simulation (sim/loop): the YuMi arm with its boards, the
# coordinator and the virtual bus.
ltp_add_gtest(sim_loop_test
  SOURCES simulation_test.cpp
  LIBS ltp_sim_loop
  LABELS "sim;loop")
target_compile_definitions(sim_loop_test PRIVATE
  LTP_MODELS_DIR="${PROJECT_SOURCE_DIR}/models"
  LTP_SIM_CONFIG_DIR="${PROJECT_SOURCE_DIR}/sim/config")
target_link_libraries(sim_loop_test PRIVATE ltp_sim_plant)
