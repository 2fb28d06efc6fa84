# ltpd's parts as a library (docs/daemon.md): the deadline cycle clock and its statistics,
# real-time settings, the control socket (server and client), and the daemon's logic (cycle,
# control requests, teach/save/list/replay/export) over the ArmControl interface, and the
# worker thread that does the file requests' work off the cycle thread.
find_package(Threads REQUIRED)
add_library(ltp_daemon
  src/cycle_clock.cpp
  src/realtime.cpp
  src/control_socket.cpp
  src/file_worker.cpp
  src/daemon.cpp)
target_include_directories(ltp_daemon PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ltp_daemon PUBLIC ltp_host_mode ltp_teach ltp_protocol ltp_identify_plan Threads::Threads)
ltp_project_warnings(ltp_daemon)

# The adapter of the host's Coordinator (host/coordinator) to ArmControl: what ltpd runs.
if(TARGET ltp_coordinator)
  add_library(ltp_daemon_coordinator src/coordinator_arm.cpp src/board_configuration.cpp)
  target_link_libraries(ltp_daemon_coordinator PUBLIC ltp_daemon ltp_coordinator ltp_host)
  ltp_project_warnings(ltp_daemon_coordinator)
endif()
