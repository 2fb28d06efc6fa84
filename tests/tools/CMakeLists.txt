# Tests of the programs as programs (command lines, offline file commands) and of the docs'
# index of the papers (the daemon's parts are tested in tests/host/daemon).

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

# docs/equations.md against the code's "// Implements seed ..." tags, and that the check can fail
# (the same docs against a tree without any code).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME tools.equation_tags COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/equation_tags.py ${CMAKE_SOURCE_DIR})
add_test(NAME tools.equation_tags_detects_a_missing_tag
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/equation_tags_detects.sh ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/equation_tags.py ${CMAKE_SOURCE_DIR})
set_tests_properties(tools.equation_tags tools.equation_tags_detects_a_missing_tag PROPERTIES LABELS "host;tools" TIMEOUT 30)
