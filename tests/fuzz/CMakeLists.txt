# libFuzzer targets for every decoder and the receive paths (links, joint node), built with
# clang (-fsanitize=fuzzer,address,undefined) as a separate CMake project (tests/fuzz/project)
# because the main tree uses gcc. ctest runs each for a bounded number of executions; for a
# longer run see docs/protocol.md ("Fuzzing").
#
# LTP_FUZZ_RUNS: executions per target in ctest (default 10000: the 11 targets took 34-53 s at
# 20000 on the shared, loaded 2-core machine).
# Not built in a tree that is itself sanitized (the asan preset): the fuzzers carry ASan and
# UBSan already, and building them twice would only cost time.
set(LTP_FUZZ_RUNS 10000 CACHE STRING "libFuzzer executions per fuzz target in ctest")
set(LTP_FUZZ_TARGETS
  fuzz_decode_emergency_stop fuzz_decode_fault_report fuzz_decode_mode_command fuzz_decode_sync
  fuzz_decode_state fuzz_decode_fd_reference fuzz_decode_parameter_request fuzz_decode_parameter_response
  fuzz_links fuzz_joint_node fuzz_bit_timing fuzz_recording_reader fuzz_urdf_loader fuzz_config_loader)

if(CMAKE_CXX_FLAGS MATCHES "-fsanitize")
  return()
endif()

find_program(LTP_CLANGXX NAMES clang++-14 clang++)
set(_skip_reason "")
if(NOT LTP_CLANGXX)
  set(_skip_reason "clang++ not found (Debian clang-14)")
else()
  # libFuzzer's runtime ships separately (Debian libclang-rt-14-dev); check that a fuzzer links.
  set(_probe_dir ${CMAKE_CURRENT_BINARY_DIR}/probe)
  file(WRITE ${_probe_dir}/probe.cpp
    "#include <cstddef>\n#include <cstdint>\nextern \"C\" int LLVMFuzzerTestOneInput(const uint8_t*, size_t) { return 0; }\n")
  execute_process(COMMAND ${LTP_CLANGXX} -fsanitize=fuzzer,address,undefined ${_probe_dir}/probe.cpp -o ${_probe_dir}/probe
    RESULT_VARIABLE _probe_status OUTPUT_QUIET ERROR_VARIABLE _probe_error)
  if(NOT _probe_status EQUAL 0)
    string(REGEX REPLACE "\n.*" "" _probe_error "${_probe_error}")
    set(_skip_reason "clang cannot link a libFuzzer target (libclang-rt-14-dev missing?): ${_probe_error}")
  endif()
endif()

if(_skip_reason)
  message(STATUS "fuzz tests skipped: ${_skip_reason}")
  foreach(target IN LISTS LTP_FUZZ_TARGETS)
    add_test(NAME fuzz.${target} COMMAND ${CMAKE_COMMAND} -E echo "SKIPPED: ${_skip_reason}")
    set_tests_properties(fuzz.${target} PROPERTIES LABELS fuzz SKIP_REGULAR_EXPRESSION "SKIPPED:")
  endforeach()
  return()
endif()

include(ExternalProject)
set(LTP_FUZZ_BINARY_DIR ${CMAKE_BINARY_DIR}/fuzz)
# Through ccache like the host trees (top-level CMakeLists.txt): the instrumented loaders were
# the largest part of a fresh clone's build.
set(_fuzz_launcher "")
if(LTP_CCACHE AND LTP_CCACHE_PROGRAM)
  set(_fuzz_launcher -DCMAKE_CXX_COMPILER_LAUNCHER=${LTP_CCACHE_PROGRAM})
endif()
set(_byproducts "")
foreach(target IN LISTS LTP_FUZZ_TARGETS)
  list(APPEND _byproducts ${LTP_FUZZ_BINARY_DIR}/${target})
endforeach()
ExternalProject_Add(ltp_fuzz_targets
  SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/project
  BINARY_DIR ${LTP_FUZZ_BINARY_DIR}
  CMAKE_GENERATOR Ninja
  CMAKE_ARGS -DCMAKE_CXX_COMPILER=${LTP_CLANGXX} -DCMAKE_BUILD_TYPE=RelWithDebInfo -DLTP_SOURCE_DIR=${CMAKE_SOURCE_DIR}
             ${_fuzz_launcher}
  BUILD_ALWAYS ON
  BUILD_BYPRODUCTS ${_byproducts}
  INSTALL_COMMAND ""
  USES_TERMINAL_BUILD ON)

foreach(target IN LISTS LTP_FUZZ_TARGETS)
  add_test(NAME fuzz.${target}
    COMMAND ${LTP_FUZZ_BINARY_DIR}/${target} -runs=${LTP_FUZZ_RUNS} -seed=1 -max_len=512
            -artifact_prefix=${LTP_FUZZ_BINARY_DIR}/crash-${target}-)
  set_tests_properties(fuzz.${target} PROPERTIES LABELS fuzz TIMEOUT 120
    ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan_urdfdom.supp"
    FAIL_REGULAR_EXPRESSION "ERROR: (AddressSanitizer|UndefinedBehaviorSanitizer|libFuzzer)|runtime error|fuzz invariant failed")
endforeach()

# Inputs the long runs found (scripts/fuzz-long.sh), replayed on every run: tests/fuzz/regressions,
# named <target>.<what>.bin.
file(GLOB _regressions ${CMAKE_CURRENT_SOURCE_DIR}/regressions/*.bin)
foreach(input IN LISTS _regressions)
  get_filename_component(_full ${input} NAME)
  string(REGEX MATCH "^[a-z_]+" _target "${_full}")
  add_test(NAME fuzz.regression.${_full} COMMAND ${LTP_FUZZ_BINARY_DIR}/${_target} ${input})
  set_tests_properties(fuzz.regression.${_full} PROPERTIES LABELS fuzz TIMEOUT 60
    ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan_urdfdom.supp"
    FAIL_REGULAR_EXPRESSION "ERROR: (AddressSanitizer|UndefinedBehaviorSanitizer|libFuzzer)|runtime error|fuzz invariant failed")
endforeach()
