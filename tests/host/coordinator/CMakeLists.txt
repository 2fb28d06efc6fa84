# Tests of the host coordinator (host/coordinator), against the protocol's joint-side decoder.
ltp_add_gtest(coordinator_test
  SOURCES coordinator_test.cpp
  LIBS ltp_coordinator ltp_source_tree
  LABELS "host;coordinator")

# The no-allocation test needs Eigen's malloc guard live (an eigen_assert): it runs in the tree
# built without NDEBUG (the asan preset), see host/CMakeLists.txt.
if(LTP_ALLOCATION_TESTS)
  ltp_add_gtest(coordinator_alloc_test
    SOURCES alloc_test.cpp
    LIBS ltp_coordinator ltp_host ltp_protocol ltp_teach ltp_source_tree
    LABELS "host;coordinator")
endif()

# Benchmark of the whole host cycle (7 and 14 joints); a short smoke run in ctest.
find_package(benchmark REQUIRED)
add_executable(coordinator_bench coordinator_bench.cpp)
target_link_libraries(coordinator_bench PRIVATE ltp_coordinator ltp_source_tree benchmark::benchmark)
ltp_project_warnings(coordinator_bench)
add_test(NAME coordinator.bench_smoke COMMAND coordinator_bench --benchmark_min_time=0.01)
set_tests_properties(coordinator.bench_smoke PROPERTIES LABELS "host;coordinator;bench" TIMEOUT 60)

# The host's parameter download against the boards' own ParameterServer (node::JointNode).
ltp_add_gtest(parameter_download_test
  SOURCES parameter_download_test.cpp
  LIBS ltp_coordinator ltp_node
  LABELS "host;coordinator")
