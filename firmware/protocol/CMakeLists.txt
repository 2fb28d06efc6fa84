# The CAN protocol: one codec for the joints and the host (firmware rules, no heap).
add_library(ltp_protocol STATIC
  src/bit_timing.cpp
  src/bus_budget.cpp
  src/fields.cpp
  src/links.cpp
  src/messages.cpp
  src/parameters.cpp)
target_include_directories(ltp_protocol PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ltp_protocol PUBLIC ltp_fx ltp_crc)
ltp_firmware_rules(ltp_protocol)
target_link_libraries(ltp_firmware INTERFACE ltp_protocol)
