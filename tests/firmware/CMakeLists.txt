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
