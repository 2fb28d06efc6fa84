# Tests of the firmware-in-the-loop simulation (sim/loop): the YuMi arm with its boards, the
# coordinator and the virtual bus.
ltp_add_gtest(sim_loop_test
  SOURCES simulation_test.cpp
  LIBS ltp_sim_loop
  LABELS "sim;loop")
target_link_libraries(sim_loop_test PRIVATE ltp_sim_plant ltp_source_tree)

# The demo loop's speed against real time (Google Benchmark); a short smoke run in ctest.
find_package(benchmark REQUIRED)
add_executable(sim_loop_bench loop_bench.cpp)
target_link_libraries(sim_loop_bench PRIVATE ltp_sim_loop ltp_source_tree benchmark::benchmark)
ltp_project_warnings(sim_loop_bench)
add_test(NAME sim.loop.bench_smoke COMMAND sim_loop_bench --benchmark_min_time=0.01)
set_tests_properties(sim.loop.bench_smoke PROPERTIES LABELS "sim;bench" TIMEOUT 60)
