# The daemon's parts (host/can, host/daemon) on the host, without CAN hardware. The parts that
# need a real CAN stack run in the CAN VM: tests/vm/daemon_vcan.sh.
ltp_add_gtest(daemon_test
  SOURCES daemon_test.cpp control_socket_test.cpp cycle_clock_test.cpp socketcan_port_test.cpp kill9_test.cpp
          file_worker_test.cpp
  LIBS ltp_daemon ltp_can
  LABELS "host;daemon"
  TIMEOUT 60)

if(TARGET ltp_daemon_coordinator)
  ltp_add_gtest(daemon_coordinator_test
    SOURCES coordinator_arm_test.cpp
    LIBS ltp_daemon_coordinator ltp_source_tree
    LABELS "host;daemon"
    TIMEOUT 60)
  # ltpd's parameter download against the real joint nodes (the firmware's CAN side).
  ltp_add_gtest(daemon_board_configuration_test
    SOURCES board_configuration_test.cpp
    LIBS ltp_daemon_coordinator ltp_node ltp_source_tree
    LABELS "host;daemon"
    TIMEOUT 60)
endif()

# The `ltp` client's exit statuses without a daemon (3: not running; 2: bad usage).
if(TARGET ltp)
  add_test(NAME daemon.cli_exit_codes COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_exit_codes.sh $<TARGET_FILE:ltp>)
  set_tests_properties(daemon.cli_exit_codes PROPERTIES LABELS "host;daemon" TIMEOUT 30)
endif()

# What a file request costs the cycle, in the cycle thread (as before the worker) and on the
# worker (docs/daemon.md has the figures). The ctest smoke run uses a 12 s recording.
find_package(benchmark REQUIRED)
add_executable(daemon_bench daemon_bench.cpp)
target_link_libraries(daemon_bench PRIVATE ltp_daemon benchmark::benchmark)
ltp_project_warnings(daemon_bench)
add_test(NAME daemon.bench_smoke COMMAND daemon_bench --recording-minutes=0.2 --benchmark_filter=ExportOnTheWorker)
set_tests_properties(daemon.bench_smoke PROPERTIES LABELS "host;daemon;bench" TIMEOUT 60)

# The cycle path allocates nothing, also with a file request pending (its own executable: it
# replaces the global operator new).
ltp_add_gtest(daemon_alloc_test
  SOURCES alloc_test.cpp
  LIBS ltp_daemon
  LABELS "host;daemon"
  TIMEOUT 60)

# ltpd's start-up against the simulated arm (firmware and plant) in one process: boards
# powered after the host, an unbraked arm held through the parameter download.
if(TARGET ltp_daemon_coordinator AND TARGET ltp_sim_loop)
  ltp_add_gtest(daemon_start_up_test
    SOURCES start_up_test.cpp
    LIBS ltp_daemon_coordinator ltp_sim_loop ltp_source_tree
    LABELS "host;daemon;sim"
    TIMEOUT 60)
endif()

# `identify friction` through the daemon against the simulated arm (firmware and plant), the
# client's fit of the recording scored against the plant's LuGre friction.
if(TARGET ltp_daemon_coordinator AND TARGET ltp_sim_loop)
  ltp_add_gtest(daemon_identify_test
    SOURCES identify_test.cpp
    LIBS ltp_daemon_coordinator ltp_identify ltp_sim_loop ltp_source_tree
    LABELS "host;daemon;sim"
    TIMEOUT 120)
  # The client's report (`ltp identify friction --refit`) from the recording the test made.
  ltp_test_paths(daemon_identify_test PROGRAM ltp OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
endif()
