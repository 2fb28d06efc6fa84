# ltp_sim_loop: the firmware in the loop. The plant on the host's dynamics (any loaded robot),
# one JointNode per joint at its tick rate, the board parameter blocks, the host coordinator,
# and the timed virtual bus between them. docs/simulation.md.
add_library(ltp_sim_loop STATIC
  src/host_rigid_body_model.cpp
  src/simulated_arm.cpp
  src/simulation.cpp)
target_include_directories(ltp_sim_loop PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ltp_sim_loop PUBLIC ltp_sim_plant ltp_host ltp_node ltp_coordinator ltp_sim_can)
ltp_project_warnings(ltp_sim_loop)
