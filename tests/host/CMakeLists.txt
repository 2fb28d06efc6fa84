# Host library tests: model loading, dynamics (against Orocos KDL and by their properties),
# admittance, observer gains, wrench estimation, the per-cycle path without allocation.
ltp_add_gtest(host_dynamics_test
  SOURCES dynamics_test.cpp
  LIBS ltp_host ltp_host_kdl_reference ltp_source_tree
  LABELS host)

ltp_add_gtest(host_admittance_test
  SOURCES admittance_test.cpp
  LIBS ltp_host ltp_source_tree
  LABELS host)

foreach(name observer_gains wrench wire_scales board_parameters admittance_stability grip_damping)
  ltp_add_gtest(host_${name}_test
    SOURCES ${name}_test.cpp
    LIBS ltp_host ltp_source_tree
    LABELS host)
endforeach()

# The no-allocation test needs Eigen's malloc guard live (an eigen_assert): it runs in the tree
# built without NDEBUG (the asan preset), see host/CMakeLists.txt.
if(LTP_ALLOCATION_TESTS)
  ltp_add_gtest(host_no_allocation_test
    SOURCES no_allocation_test.cpp
    LIBS ltp_host ltp_source_tree
    LABELS host)
endif()

add_subdirectory(teach)
# The coordinator (host/coordinator) and the daemon's parts (host/daemon, host/can).
add_subdirectory(coordinator)
add_subdirectory(daemon)

ltp_add_gtest(host_friction_identification_test
  SOURCES friction_identification_test.cpp
  LIBS ltp_identify
  LABELS host)
ltp_add_gtest(host_gravity_identification_test
  SOURCES gravity_identification_test.cpp
  LIBS ltp_identify ltp_source_tree
  LABELS host)

# `ltp model` as a program (needs the ltp tool, built in this tree).
if(TARGET ltp)
  ltp_add_gtest(host_cli_model_test
    SOURCES cli_model_test.cpp
    LIBS ltp_host ltp_host_kdl_reference ltp_source_tree
    LABELS host)
  ltp_test_paths(host_cli_model_test PROGRAM ltp OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
endif()
