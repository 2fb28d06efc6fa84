# The per-joint module (docs/firmware.md): friction, dither, observers, PD, modes, watchdog.
add_library(ltp_joint STATIC
  src/parameters.cpp
  src/derived_constants.cpp
  src/joint_module.cpp)
target_include_directories(ltp_joint PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ltp_joint PUBLIC ltp_fx)
ltp_firmware_rules(ltp_joint)
if(CMAKE_CROSSCOMPILING)
  # The call graph with stack sizes, for the worst-case stack check of tick()
  # (tests/firmware/check_joint_footprint.cmake).
  target_compile_options(ltp_joint PRIVATE -fcallgraph-info=su)
endif()
target_link_libraries(ltp_firmware INTERFACE ltp_joint)
