
# CAN protocol tests (docs/protocol.md): codec, links, bus budget; `ltp bus-budget` exit codes;
# the DBC file against the codec. (The joint node's side of the transfer: tests/firmware.)
ltp_add_gtest(protocol_test
  SOURCES fields_test.cpp messages_test.cpp links_test.cpp bus_budget_test.cpp
  LIBS ltp_protocol ltp_node ltp_joint ltp_crc
  LABELS protocol TIMEOUT 60)

# `ltp bus-budget`: 0 when the load is within --max-load-percent, 1 above it, 2 on bad usage.
if(TARGET ltp)
  set(_expect ${CMAKE_CURRENT_SOURCE_DIR}/expect_exit.cmake)
  function(ltp_bus_budget_test name expected_exit)
    add_test(NAME protocol.bus_budget_cli.${name}
      COMMAND ${CMAKE_COMMAND} -DEXPECTED=${expected_exit} "-DCOMMAND=$<TARGET_FILE:ltp>;bus-budget;${ARGN}"
              -P ${_expect})
    set_tests_properties(protocol.bus_budget_cli.${name} PROPERTIES LABELS protocol TIMEOUT 30)
  endfunction()
  ltp_bus_budget_test(fd_7_joints_1khz_within_70 0 --joints 7 --rate-hz 1000 --profile fd --max-load-percent 70)
  ltp_bus_budget_test(fd_14_joints_500hz_within_70 0 --joints 14 --rate-hz 500 --profile fd --max-load-percent 70)
  ltp_bus_budget_test(classic_7_joints_250hz_within_60 0 --joints 7 --rate-hz 250 --profile classic --max-load-percent 60)
  ltp_bus_budget_test(classic_7_joints_1khz_overloaded 1 --joints 7 --rate-hz 1000 --profile classic --max-load-percent 100)
  ltp_bus_budget_test(fd_7_joints_1khz_no_sync_within_65 0 --joints 7 --rate-hz 1000 --sync no --max-load-percent 65)
  ltp_bus_budget_test(classic_without_sync_is_usage_error 2 --profile classic --sync no)
  ltp_bus_budget_test(bad_sync_value 2 --sync maybe)
  ltp_bus_budget_test(bad_joint_count 2 --joints 15)
  ltp_bus_budget_test(bad_profile 2 --profile flexray)
  ltp_bus_budget_test(not_a_number 2 --rate-hz 1k)
  ltp_bus_budget_test(missing_value 2 --joints)
  ltp_bus_budget_test(unknown_option 2 --speed 3)
  ltp_bus_budget_test(help 0 --help)
endif()

# The generated DBC files, loaded with Debian's python3-canmatrix, decode frames produced by the
# codec into the values the encoder was given. Debian's own interpreter: canmatrix is a Debian
# package, not in other Pythons that may come first on PATH.
add_executable(protocol_dbc_samples dbc_samples.cpp)
target_link_libraries(protocol_dbc_samples PRIVATE ltp_protocol)
ltp_project_warnings(protocol_dbc_samples)
find_program(LTP_DEBIAN_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(LTP_DEBIAN_PYTHON3)
  foreach(config "fd;7;ltp" "fd;14;ltp_dual_arm" "classic;7;ltp_classic")
    list(GET config 0 profile)
    list(GET config 1 joints)
    list(GET config 2 dbc)
    set(partial "")
    if(profile STREQUAL "classic")
      set(partial --partial-ok)
    endif()
    add_test(NAME protocol.dbc.canmatrix_decodes_${dbc}
      COMMAND sh -c "\"$1\" --profile ${profile} --joints ${joints} > \"$2\" && ${LTP_DEBIAN_PYTHON3} \"$3\" \"$4\" \"$2\" ${partial}" sh
              $<TARGET_FILE:protocol_dbc_samples> ${CMAKE_CURRENT_BINARY_DIR}/${dbc}_samples.jsonl
              ${CMAKE_CURRENT_SOURCE_DIR}/check_dbc.py ${LTP_DBC_DIR}/${dbc}.dbc)
    set_tests_properties(protocol.dbc.canmatrix_decodes_${dbc} PROPERTIES LABELS protocol TIMEOUT 60)
  endforeach()
endif()

# The checked-in firmware/protocol/ltp.dbc (FD, 7 joints) is the generator's output: regenerate
# it with `ltp-dbc --profile fd --joints 7 --output firmware/protocol/ltp.dbc` after a table change.
add_test(NAME protocol.dbc.checked_in_copy_is_up_to_date
  COMMAND ${CMAKE_COMMAND} -E compare_files ${CMAKE_SOURCE_DIR}/firmware/protocol/ltp.dbc ${LTP_DBC_DIR}/ltp.dbc)
set_tests_properties(protocol.dbc.checked_in_copy_is_up_to_date PROPERTIES LABELS protocol TIMEOUT 30)

# Host cost of the codec and the node; a short smoke run in ctest, full runs by hand:
#   build/<tree>/bin/protocol_benchmark
find_package(benchmark REQUIRED)
add_executable(protocol_benchmark protocol_benchmark.cpp)
target_link_libraries(protocol_benchmark PRIVATE ltp_protocol ltp_node benchmark::benchmark)
ltp_project_warnings(protocol_benchmark)
add_test(NAME protocol.benchmark_smoke COMMAND protocol_benchmark --benchmark_min_time=0.01)
set_tests_properties(protocol.benchmark_smoke PROPERTIES LABELS "protocol;bench" TIMEOUT 60)
