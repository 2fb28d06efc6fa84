# SocketCAN port (Linux raw CAN sockets, classic and FD) for ltpd and ltp-joint-sim.
add_library(ltp_can src/socketcan_port.cpp)
target_include_directories(ltp_can PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ltp_can PUBLIC ltp_protocol)
ltp_project_warnings(ltp_can)
