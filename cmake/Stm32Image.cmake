# The flashable STM32G474 joint image (Cortex-M4 tree only), included from
# board/stm32g474/CMakeLists.txt.
#
#   ltp_joint_stm32g474.elf / .bin / .hex / .map / .size.txt   in <tree>/board/stm32g474/
#   flash-openocd   flash with OpenOCD (Debian openocd) over an ST-LINK, target/stm32g4x.cfg
#   flash-stlink    flash with st-flash (Debian stlink-tools)
#
# Options:
#   LTP_STM32_HSE_HZ   0 (default): SYSCLK from HSI16; else the HSE crystal's frequency in Hz
#                      (board/stm32g474/target/board_config.hpp checks that 170 MHz is exact)
#   LTP_STM32_NODE_ID  1 (default): the joint number of a board whose flash holds no valid
#                      parameter record (one image per joint until the board block can be
#                      written over the bus)
#
# Every object of the image's interrupt paths is compiled with -fcallgraph-info=su, so the
# host tree's ctest board.stm32g474.stack can compute each path's worst-case stack
# (board/stm32g474/tools/stack_usage.py).
set(LTP_STM32_HSE_HZ 0 CACHE STRING "STM32G474 HSE crystal frequency in Hz; 0 runs from HSI16")
set(LTP_STM32_NODE_ID 1 CACHE STRING "STM32G474 joint number (1..14) used when flash holds no parameter record")
if(NOT LTP_STM32_NODE_ID MATCHES "^[0-9]+$" OR LTP_STM32_NODE_ID LESS 1 OR LTP_STM32_NODE_ID GREATER 14)
  message(FATAL_ERROR "LTP_STM32_NODE_ID must be a joint number 1..14, not '${LTP_STM32_NODE_ID}'")
endif()
if(NOT LTP_STM32_HSE_HZ MATCHES "^[0-9]+$")
  message(FATAL_ERROR "LTP_STM32_HSE_HZ must be a frequency in Hz (0: HSI16), not '${LTP_STM32_HSE_HZ}'")
endif()

set(stm32_dir ${CMAKE_CURRENT_SOURCE_DIR})
set(stm32_ld ${stm32_dir}/target/stm32g474.ld)

add_executable(ltp_joint_stm32g474
  ${stm32_dir}/target/startup.cpp
  ${stm32_dir}/target/fault.cpp
  ${stm32_dir}/target/clock.cpp
  ${stm32_dir}/target/fdcan.cpp
  ${stm32_dir}/target/peripherals.cpp
  ${stm32_dir}/target/joint_board.cpp
  ${stm32_dir}/target/main.cpp)
set_target_properties(ltp_joint_stm32g474 PROPERTIES SUFFIX ".elf")
target_include_directories(ltp_joint_stm32g474 PRIVATE ${stm32_dir}/target)
target_compile_definitions(ltp_joint_stm32g474 PRIVATE LTP_STM32_HSE_HZ=${LTP_STM32_HSE_HZ}
  LTP_STM32_NODE_ID=${LTP_STM32_NODE_ID})
target_link_libraries(ltp_joint_stm32g474 PRIVATE ltp_stm32g474_logic ltp_node)
ltp_firmware_rules(ltp_joint_stm32g474)
# The reset handler calls main(), which ISO C++ reserves to the hosted runtime (-Wpedantic).
set_source_files_properties(${stm32_dir}/target/startup.cpp PROPERTIES COMPILE_OPTIONS -Wno-pedantic)
target_link_options(ltp_joint_stm32g474 PRIVATE -T${stm32_ld}
  -Wl,-Map=$<TARGET_FILE_DIR:ltp_joint_stm32g474>/ltp_joint_stm32g474.map -Wl,--print-memory-usage)
set_property(TARGET ltp_joint_stm32g474 APPEND PROPERTY LINK_DEPENDS ${stm32_ld})

# Call graph with stack sizes for every library in the interrupt paths (ltp_joint sets it
# itself). Adding an output-only option to the other firmware libraries of this tree changes
# none of their code.
foreach(lib ltp_joint_stm32g474 ltp_stm32g474_logic ltp_node ltp_protocol ltp_crc)
  target_compile_options(${lib} PRIVATE -fcallgraph-info=su)
endforeach()

set(stm32_out $<TARGET_FILE_DIR:ltp_joint_stm32g474>/ltp_joint_stm32g474)
add_custom_command(TARGET ltp_joint_stm32g474 POST_BUILD
  COMMAND ${CMAKE_OBJCOPY} -O binary $<TARGET_FILE:ltp_joint_stm32g474> ${stm32_out}.bin
  COMMAND ${CMAKE_OBJCOPY} -O ihex $<TARGET_FILE:ltp_joint_stm32g474> ${stm32_out}.hex
  COMMAND ${CMAKE_SIZE} -A $<TARGET_FILE:ltp_joint_stm32g474> > ${stm32_out}.size.txt
  VERBATIM)

# Flashing: a clear message, not a CMake error, when the tool is missing.
foreach(tool openocd stlink)
  add_custom_target(flash-${tool}
    COMMAND ${CMAKE_COMMAND} -DTOOL=${tool} -DELF=$<TARGET_FILE:ltp_joint_stm32g474> -DBIN=${stm32_out}.bin
      -P ${CMAKE_CURRENT_LIST_DIR}/Stm32Flash.cmake
    DEPENDS ltp_joint_stm32g474
    USES_TERMINAL
    COMMENT "Flashing ltp_joint_stm32g474 with ${tool}")
endforeach()

# The control tick's computation (no peripherals) as a QEMU benchmark image: instruction
# counts on the Cortex-M4 model (board/stm32g474/bench/tick_bench.cpp; ctest
# board.stm32g474.bench.tick in the host tree).
add_executable(stm32bench_tick ${stm32_dir}/bench/tick_bench.cpp)
target_link_libraries(stm32bench_tick PRIVATE ltp_stm32g474_logic ltp_node ltp_fwtest_support)
ltp_firmware_rules(stm32bench_tick)
ltp_qemu_image(stm32bench_tick)
