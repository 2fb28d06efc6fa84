# ltp-joint-sim: the simulated arm on SocketCAN (the simulation's loop behind a real CAN
# interface, for ltpd and the VM test; docs/daemon.md). Here, not in host/apps: it is the
# simulation's program, and nothing in host/ depends on sim/.
add_executable(ltp-joint-sim ltp-joint-sim/main.cpp)
target_link_libraries(ltp-joint-sim PRIVATE ltp_sim_loop ltp_can ltp_host ltp_program_options)
ltp_project_warnings(ltp-joint-sim)
