# Host tree test suite. The folders mirror the source tree:
#   firmware/portable/  firmware test programs run on the host and on the Cortex-M4 target
#   firmware/           GoogleTest tests of the firmware code on the host (fx, joint, node)
#   firmware/rules/     the canary image of the forbidden-symbol rule (Cortex-M4 tree only)
#   board/              the board support (register models, drivers)
#   host/               host/: dynamics, admittance, observer design, identify, teach,
#                       coordinator/ and daemon/ (with host/can)
#   protocol/           firmware/protocol, the codec shared by boards and host
#   sim/                sim/: can, plant, loop, scenarios
#   fuzz/, tools/, vm/  libFuzzer targets, the programs as programs, the CAN VM tests
include(LtpTesting)

add_subdirectory(firmware/portable)
foreach(name IN LISTS LTP_PORTABLE_FIRMWARE_TESTS)
  add_test(NAME firmware.host.${name} COMMAND fwtest_${name})
  set_tests_properties(firmware.host.${name} PROPERTIES LABELS "firmware"
    PASS_REGULAR_EXPRESSION "RESULT passed" FAIL_REGULAR_EXPRESSION "FAIL ")
endforeach()

add_subdirectory(firmware)

foreach(dir board host protocol sim fuzz tools vm)
  add_subdirectory(${dir})
endforeach()

if(LTP_TARGET_TESTS)
  include(LtpTargetTests)
endif()
