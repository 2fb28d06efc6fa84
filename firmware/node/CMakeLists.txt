# The joint node: the glue between the CAN codec and the joint module (docs/protocol.md).
add_library(ltp_node STATIC src/joint_node.cpp)
target_include_directories(ltp_node PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ltp_node PUBLIC ltp_protocol ltp_joint)
ltp_firmware_rules(ltp_node)
target_link_libraries(ltp_firmware INTERFACE ltp_node)
