# Host tree test suite. Layout:
#   firmware/portable/  firmware test programs run on the host and on the Cortex-M4 target
#   firmware/           GoogleTest tests of the firmware code on the host (properties, reference)
#   firmware/rules/     the canary image of the forbidden-symbol rule (Cortex-M4 tree only)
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
