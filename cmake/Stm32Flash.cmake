# cmake -DTOOL=openocd|stlink -DELF=<image.elf> -DBIN=<image.bin> -P Stm32Flash.cmake
# Flashes the STM32G474 joint image through an ST-LINK probe on SWD; see docs/board.md.
cmake_minimum_required(VERSION 3.25)
if(TOOL STREQUAL "openocd")
  find_program(OPENOCD openocd)
  if(NOT OPENOCD)
    message(FATAL_ERROR "flash-openocd: 'openocd' is not installed. On Debian: sudo apt-get install openocd\n"
      "Or flash by hand: openocd -f interface/stlink.cfg -f target/stm32g4x.cfg -c \"program ${ELF} verify reset exit\"")
  endif()
  execute_process(COMMAND ${OPENOCD} -f interface/stlink.cfg -f target/stm32g4x.cfg
    -c "program ${ELF} verify reset exit" RESULT_VARIABLE rc)
elseif(TOOL STREQUAL "stlink")
  find_program(ST_FLASH st-flash)
  if(NOT ST_FLASH)
    message(FATAL_ERROR "flash-stlink: 'st-flash' is not installed. On Debian: sudo apt-get install stlink-tools\n"
      "Or flash by hand: st-flash --reset write ${BIN} 0x08000000")
  endif()
  execute_process(COMMAND ${ST_FLASH} --reset write ${BIN} 0x08000000 RESULT_VARIABLE rc)
else()
  message(FATAL_ERROR "Stm32Flash.cmake: TOOL must be openocd or stlink, not '${TOOL}'")
endif()
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "flashing with ${TOOL} failed (exit ${rc}): is the probe connected and the board powered?")
endif()
