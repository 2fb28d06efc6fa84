# Tests of host tools and programs that need no hardware: the daemon's parts (tests/tools/daemon).
add_subdirectory(daemon)

# --help, -h, --version and unknown options alike in every program (tools/common program_options.hpp).
if(TARGET ltp AND TARGET ltpd AND TARGET ltp-sim AND TARGET ltp-joint-sim AND TARGET ltp-dbc)
  add_test(NAME tools.program_options
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/program_options.sh ${PROJECT_VERSION} $<TARGET_FILE:ltp> $<TARGET_FILE:ltpd>
      $<TARGET_FILE:ltp-sim> $<TARGET_FILE:ltp-joint-sim> $<TARGET_FILE:ltp-dbc>)
  set_tests_properties(tools.program_options PROPERTIES LABELS "host;tools" TIMEOUT 30)
endif()

# `ltp demo info|check|export FILE` offline, on a whole and a damaged recording.
if(TARGET ltp AND TARGET ltp-sim)
  add_test(NAME tools.demo_cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/demo_cli.sh $<TARGET_FILE:ltp> $<TARGET_FILE:ltp-sim>)
  set_tests_properties(tools.demo_cli PROPERTIES LABELS "host;tools" TIMEOUT 60)
endif()
