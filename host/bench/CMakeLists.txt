# Google Benchmark of the host's per-cycle code against Orocos KDL (docs/host.md). Not a timed
# unit test: ctest only runs it once, briefly, to show it works (label bench).
find_package(benchmark REQUIRED)
add_executable(host_bench host_bench.cpp)
target_link_libraries(host_bench PRIVATE ltp_host ltp_host_kdl_reference ltp_source_tree benchmark::benchmark)
ltp_project_warnings(host_bench)
add_test(NAME host.bench.smoke COMMAND host_bench --benchmark_min_time=0.002)
set_tests_properties(host.bench.smoke PROPERTIES LABELS "bench;host" TIMEOUT 60)
