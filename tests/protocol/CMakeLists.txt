# CAN protocol tests (docs/protocol.md): codec, links, parameter transfer through the joint
# node, bus budget; `ltp bus-budget` exit codes; the DBC file against the codec.
ltp_add_gtest(protocol_test
  SOURCES fields_test.cpp messages_test.cpp links_test.cpp node_test.cpp bus_budget_test.cpp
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
  ltp_bus_budget_test(bad_joint_count 2 --joints 15)
  ltp_bus_budget_test(bad_profile 2 --profile flexray)
  ltp_bus_budget_test(not_a_number 2 --rate-hz 1k)
  ltp_bus_budget_test(missing_value 2 --joints)
  ltp_bus_budget_test(unknown_option 2 --speed 3)
  ltp_bus_budget_test(help 0 --help)
endif()
