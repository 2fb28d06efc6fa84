# Host library tests: model loading, dynamics (against Orocos KDL and by their properties),
# admittance, observer gains, wrench estimation, the per-cycle path without allocation.
ltp_add_gtest(host_dynamics_test
  SOURCES dynamics_test.cpp
  LIBS ltp_host ltp_host_kdl_reference
  LABELS host)
target_compile_definitions(host_dynamics_test PRIVATE LTP_MODELS_DIR="${CMAKE_SOURCE_DIR}/models")

add_subdirectory(teach)
