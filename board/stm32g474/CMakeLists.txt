# STM32G474 controller board.
#   include/ltp/board/stm32g474/, src/  portable, register-level logic: FDCAN message RAM
#                                        elements, bit timing and register plan (filters),
#                                        bus-off recovery, clock/PLL and IWDG arithmetic, SPSC
#                                        queue, double buffer, two-copy parameter store, AS5047P
#                                        frames, ADC current, torque-to-current. Built in both
#                                        trees; tested on the host (tests/board/).
#   target/                              the hardware: registers (RM0440), startup, linker
#                                        script, clock, drivers, main; Cortex-M4 tree only
#                                        (cmake/Stm32Image.cmake).
add_library(ltp_stm32g474_logic STATIC
  src/fdcan_bit_timing.cpp
  src/fdcan_message_ram.cpp
  src/fdcan_config.cpp)
target_include_directories(ltp_stm32g474_logic PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ltp_stm32g474_logic PUBLIC ltp_fx ltp_crc ltp_protocol)
ltp_firmware_rules(ltp_stm32g474_logic)

if(CMAKE_CROSSCOMPILING)
  include(Stm32Image)
endif()
