# Host GoogleTest tests of the firmware code: fixed-point properties, the joint module against
# its double-precision reference, and the module's behaviour (modes, watchdog, faults, bad input).
ltp_add_gtest(fx_property_test SOURCES fx_property_test.cpp LIBS ltp_fx LABELS "firmware;property")
ltp_add_gtest(fx_scale_sigmoid_test SOURCES fx_scale_sigmoid_test.cpp LIBS ltp_fx LABELS "firmware;property")

add_library(ltp_joint_reference STATIC reference/joint_reference.cpp)
target_include_directories(ltp_joint_reference PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/reference)
target_link_libraries(ltp_joint_reference PUBLIC ltp_joint)
ltp_project_warnings(ltp_joint_reference)

ltp_add_gtest(joint_parameters_test SOURCES joint_parameters_test.cpp LIBS ltp_joint LABELS "firmware")
ltp_add_gtest(joint_module_test SOURCES joint_module_test.cpp LIBS ltp_joint LABELS "firmware")
ltp_add_gtest(joint_reference_test SOURCES joint_reference_test.cpp LIBS ltp_joint_reference LABELS "firmware")
# The joint node (firmware/node): the module behind its CAN side, the parameter server.
ltp_add_gtest(node_test SOURCES node_test.cpp LIBS ltp_node ltp_protocol ltp_joint ltp_crc LABELS "firmware;protocol")

# Footprint of the joint module in the Cortex-M4 tree (built by cmake/LtpTargetTests.cmake):
# flash <= 16 KiB, worst-case stack of tick() <= 512 B (RAM per instance: a static_assert in
# joint_module.hpp). The second test runs the same check with bounds the module exceeds and
# must fail: the check can detect a violation.
if(LTP_TARGET_TESTS)
  find_program(LTP_ARM_SIZE arm-none-eabi-size REQUIRED)
  set(joint_footprint_args
    -DSIZE=${LTP_ARM_SIZE}
    -DOBJ_DIR=${CMAKE_BINARY_DIR}/cortex-m4/firmware/joint/CMakeFiles/ltp_joint.dir/src
    -DENTRY=_ZN3ltp5joint11JointModule4tickERKNS0_11BoardInputsE)
  add_test(NAME firmware.target.joint_footprint
    COMMAND ${CMAKE_COMMAND} ${joint_footprint_args} -DFLASH_LIMIT=16384 -DSTACK_LIMIT=512
      -P ${CMAKE_CURRENT_SOURCE_DIR}/check_joint_footprint.cmake)
  add_test(NAME firmware.target.joint_footprint_detects_excess
    COMMAND ${CMAKE_COMMAND} ${joint_footprint_args} -DFLASH_LIMIT=1024 -DSTACK_LIMIT=64
      -P ${CMAKE_CURRENT_SOURCE_DIR}/check_joint_footprint.cmake)
  # Passes only on the over-bounds verdict (not on any other error, e.g. missing objects).
  set_tests_properties(firmware.target.joint_footprint_detects_excess PROPERTIES
    PASS_REGULAR_EXPRESSION "footprint over its bounds: flash [0-9]+ > 1024; stack [0-9]+ >")
  set_tests_properties(firmware.target.joint_footprint firmware.target.joint_footprint_detects_excess
    PROPERTIES LABELS "target;firmware")
endif()
