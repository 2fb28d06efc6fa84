# STM32G474 controller board.
#   include/ltp/board/stm32g474/, src/  portable, register-level logic: FDCAN message RAM
#                                        elements and bit timing, SPSC queue, double buffer,
#                                        CRC and two-copy parameter store, AS5047P frames,
#                                        ADC current and torque-to-current conversion. Built in
#                                        both trees; tested on the host (tests/board/).
#   target/                              the hardware: registers (RM0440), startup, clock,
#                                        drivers, main; Cortex-M4 tree only.
add_library(ltp_stm32g474_logic STATIC
  src/fdcan_bit_timing.cpp
  src/fdcan_message_ram.cpp)
target_include_directories(ltp_stm32g474_logic PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ltp_stm32g474_logic PUBLIC ltp_fx ltp_crc)
ltp_firmware_rules(ltp_stm32g474_logic)
