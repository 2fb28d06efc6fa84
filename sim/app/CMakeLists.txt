# ltp-sim: scenarios (the default demo, the papers' figures) on the firmware-in-the-loop
# simulation; the scenarios are a library so that tests run them with short durations.
find_package(yaml-cpp REQUIRED)
# One file per scenario; guided_session and scenario_output are what they share.
add_library(ltp_sim_scenarios STATIC src/sim_config.cpp src/estimate_quality.cpp src/scenario_output.cpp
  src/guided_session.cpp src/scenarios.cpp
  src/demo_scenario.cpp src/fig5_scenario.cpp src/fig6_scenario.cpp src/wall_scenario.cpp
  src/wrist_bench_scenarios.cpp src/fig8_scenario.cpp src/energy_scenario.cpp src/soak_scenario.cpp
  src/identification_session.cpp src/identify_scenario.cpp src/identify_gravity_scenario.cpp)
target_include_directories(ltp_sim_scenarios PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ltp_sim_scenarios PUBLIC ltp_sim_loop ltp_teach ltp_source_tree PRIVATE ltp_identify yaml-cpp ltp_yaml_checks)
ltp_project_warnings(ltp_sim_scenarios)

add_executable(ltp-sim src/main.cpp)
target_link_libraries(ltp-sim PRIVATE ltp_sim_scenarios ltp_program_options)
ltp_project_warnings(ltp-sim)
