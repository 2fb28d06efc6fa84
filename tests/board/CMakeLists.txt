# Host unit tests of the STM32G474 board's register-level logic (board/stm32g474/src and
# include/), against the layouts RM0440 documents; and, with LTP_TARGET_TESTS, checks of the
# board image built in the nested Cortex-M4 tree (cmake/Stm32TargetChecks.cmake).
ltp_add_gtest(board_stm32g474_test
  SOURCES fdcan_message_ram_test.cpp fdcan_bit_timing_test.cpp handoff_test.cpp
          parameter_store_test.cpp board_interfaces_test.cpp fdcan_config_test.cpp
          bus_off_recovery_test.cpp clock_config_test.cpp
  LIBS ltp_stm32g474_logic ltp_protocol
  LABELS "board")

if(LTP_TARGET_TESTS)
  include(Stm32TargetChecks)
endif()

# The FDCAN driver itself (board/stm32g474/target/fdcan.cpp) against a model of its registers:
# the same source, built with LTP_STM32_FAKE_REGISTERS (target/registers.hpp).
ltp_add_gtest(board_stm32g474_driver_test
  SOURCES fdcan_driver_test.cpp ${CMAKE_SOURCE_DIR}/board/stm32g474/target/fdcan.cpp
  LIBS ltp_stm32g474_logic ltp_protocol
  LABELS "board")
target_include_directories(board_stm32g474_driver_test PRIVATE ${CMAKE_SOURCE_DIR}/board/stm32g474/target)
target_compile_definitions(board_stm32g474_driver_test PRIVATE LTP_STM32_FAKE_REGISTERS)

# The clock start-up (target/clock.cpp) against a model of RCC, PWR, FLASH and DWT.
ltp_add_gtest(board_stm32g474_clock_test
  SOURCES clock_driver_test.cpp ${CMAKE_SOURCE_DIR}/board/stm32g474/target/clock.cpp
  LIBS ltp_stm32g474_logic
  LABELS "board")
target_include_directories(board_stm32g474_clock_test PRIVATE ${CMAKE_SOURCE_DIR}/board/stm32g474/target)
target_compile_definitions(board_stm32g474_clock_test PRIVATE LTP_STM32_FAKE_REGISTERS)

# The peripheral drivers (target/peripherals.cpp: parameter flash, IWDG, TIM6) against a model
# of their registers (FLASH interface and array, IWDG, TIM6, NVIC),
# and the two-copy store through it.
ltp_add_gtest(board_stm32g474_peripherals_test
  SOURCES flash_driver_test.cpp ${CMAKE_SOURCE_DIR}/board/stm32g474/target/peripherals.cpp
          ${CMAKE_SOURCE_DIR}/board/stm32g474/target/clock.cpp
  LIBS ltp_stm32g474_logic
  LABELS "board")
target_include_directories(board_stm32g474_peripherals_test PRIVATE ${CMAKE_SOURCE_DIR}/board/stm32g474/target)
target_compile_definitions(board_stm32g474_peripherals_test PRIVATE LTP_STM32_FAKE_REGISTERS)
