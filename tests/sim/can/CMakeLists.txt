# Tests of the timed virtual CAN bus (sim/can).
ltp_add_gtest(sim_can_test
  SOURCES bus_timing_test.cpp bus_fault_test.cpp protocol_traffic_test.cpp bus_random_ops_test.cpp
  LIBS ltp_sim_can
  LABELS "sim;can"
  TIMEOUT 60)

# The candump log read back by two independent tools: can-utils log2asc and python-can's
# CanutilsLogReader (Debian can-utils, python3-can; scripts/setup-deps.sh installs both).
# The python found first on PATH may lack python-can (e.g. a pyenv shim), so the Debian one
# is tried first, and each candidate must import can.
find_program(LTP_LOG2ASC_PROGRAM log2asc)
set(LTP_PYTHON_CAN_PROGRAM "")
foreach(candidate /usr/bin/python3 python3)
  unset(_ltp_py CACHE)
  find_program(_ltp_py NAMES ${candidate})
  if(_ltp_py)
    execute_process(COMMAND ${_ltp_py} -c "import can" RESULT_VARIABLE _ltp_py_rc OUTPUT_QUIET ERROR_QUIET)
    if(_ltp_py_rc EQUAL 0)
      set(LTP_PYTHON_CAN_PROGRAM ${_ltp_py})
      break()
    endif()
  endif()
endforeach()
unset(_ltp_py CACHE)
if(NOT LTP_LOG2ASC_PROGRAM)
  set(LTP_LOG2ASC_PROGRAM "")
endif()
ltp_add_gtest(sim_can_log_test
  SOURCES candump_log_test.cpp
  LIBS ltp_sim_can
  LABELS "sim;can"
  TIMEOUT 60)
target_compile_definitions(sim_can_log_test PRIVATE
  LTP_LOG2ASC="${LTP_LOG2ASC_PROGRAM}" LTP_PYTHON_CAN="${LTP_PYTHON_CAN_PROGRAM}")

# No heap per frame in steady state: its own program, since it replaces operator new.
ltp_add_gtest(sim_can_alloc_test
  SOURCES alloc_test.cpp
  LIBS ltp_sim_can
  LABELS "sim;can"
  TIMEOUT 60)
# GCC 12 pairs the replaced operator new/delete (malloc/free inside) across inlining and
# warns about a mismatch that is none.
target_compile_options(sim_can_alloc_test PRIVATE -Wno-mismatched-new-delete)

# Frames per second of the bus itself; a short smoke run in ctest, full runs by hand:
#   build/<tree>/bin/sim_can_benchmark
find_package(benchmark REQUIRED)
add_executable(sim_can_benchmark bus_benchmark.cpp)
target_link_libraries(sim_can_benchmark PRIVATE ltp_sim_can benchmark::benchmark)
ltp_project_warnings(sim_can_benchmark)
add_test(NAME sim.can.benchmark_smoke COMMAND sim_can_benchmark --benchmark_min_time=0.01)
set_tests_properties(sim.can.benchmark_smoke PROPERTIES LABELS "sim;bench" TIMEOUT 60)

# The same traffic for a fixed simulated time, for instruction counts under valgrind
# (docs/virtual-bus.md); not a test.
add_executable(sim_can_traffic bus_traffic_main.cpp)
target_link_libraries(sim_can_traffic PRIVATE ltp_sim_can)
ltp_project_warnings(sim_can_traffic)
