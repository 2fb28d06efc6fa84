# ltp_sim_can: the timed virtual CAN bus (arbitration, exact frame timing from the protocol's
# bit timing, fault injection, bus-off) and candump logging. docs/virtual-bus.md.
add_library(ltp_sim_can STATIC
  src/virtual_bus.cpp
  src/candump_log.cpp)
target_include_directories(ltp_sim_can PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ltp_sim_can PUBLIC ltp_protocol)
ltp_project_warnings(ltp_sim_can)
