# Host tree: build the Cortex-M4 tree as a nested project and register its images as tests.
#
#   firmware.target.<name>   the portable test program under QEMU (mps2-an386, semihosting):
#                            must pass there, and its OUT lines must equal the host build's
#   firmware.bench.<name>    an instruction-count benchmark under QEMU -icount shift=0, run
#                            twice: both runs must print identical figures
#   firmware.rules.*         no image links heap or exception support, and the check itself
#                            detects a deliberately bad image
include(ExternalProject)

find_program(LTP_ARM_CXX arm-none-eabi-g++)
find_program(LTP_ARM_NM arm-none-eabi-nm)
find_program(LTP_QEMU_ARM qemu-system-arm)
if(NOT LTP_ARM_CXX OR NOT LTP_ARM_NM OR NOT LTP_QEMU_ARM)
  message(FATAL_ERROR
    "LTP_TARGET_TESTS=ON needs arm-none-eabi-g++, arm-none-eabi-nm and qemu-system-arm.\n"
    "Install them with scripts/setup-deps.sh, or configure with -DLTP_TARGET_TESTS=OFF.")
endif()

set(LTP_M4_DIR ${CMAKE_BINARY_DIR}/cortex-m4)
ExternalProject_Add(ltp_cortex_m4
  SOURCE_DIR ${CMAKE_SOURCE_DIR}
  BINARY_DIR ${LTP_M4_DIR}
  CMAKE_GENERATOR Ninja
  CMAKE_ARGS
    -DCMAKE_TOOLCHAIN_FILE=${CMAKE_SOURCE_DIR}/cmake/toolchain-arm-none-eabi-cortex-m4.cmake
    -DCMAKE_BUILD_TYPE=Release
  INSTALL_COMMAND ""
  BUILD_ALWAYS TRUE
  USES_TERMINAL_BUILD TRUE)

# QEMU's options travel to the scripts as one argument, '|'-separated (a ';' list would be split
# into separate arguments by add_test).
set(LTP_QEMU_ARGS
  "-M|mps2-an386|-nographic|-monitor|none|-serial|none|-semihosting-config|enable=on,target=native,chardev=semihost|-chardev|stdio,id=semihost")
set(LTP_M4_PROGRAM_DIR ${LTP_M4_DIR}/tests/firmware/portable)

foreach(name IN LISTS LTP_PORTABLE_FIRMWARE_TESTS)
  add_test(NAME firmware.target.${name}
    COMMAND ${CMAKE_COMMAND}
      -DQEMU=${LTP_QEMU_ARM} "-DQEMU_ARGS=${LTP_QEMU_ARGS}"
      -DIMAGE=${LTP_M4_PROGRAM_DIR}/fwtest_${name}.elf
      -DHOST_EXE=$<TARGET_FILE:fwtest_${name}>
      -P ${CMAKE_SOURCE_DIR}/cmake/RunTargetTest.cmake)
  set_tests_properties(firmware.target.${name} PROPERTIES LABELS "target;firmware" TIMEOUT 300)
endforeach()

foreach(name IN LISTS LTP_TARGET_BENCHMARKS)
  add_test(NAME firmware.bench.${name}
    COMMAND ${CMAKE_COMMAND}
      -DQEMU=${LTP_QEMU_ARM} "-DQEMU_ARGS=${LTP_QEMU_ARGS}|-icount|shift=0"
      -DIMAGE=${LTP_M4_PROGRAM_DIR}/fwbench_${name}.elf
      -DREPORT=${CMAKE_BINARY_DIR}/bench/${name}.txt
      -P ${CMAKE_SOURCE_DIR}/cmake/RunTargetBenchmark.cmake)
  set_tests_properties(firmware.bench.${name} PROPERTIES LABELS "target;firmware;bench" TIMEOUT 300)
endforeach()

add_test(NAME firmware.rules.no_heap_no_exceptions
  COMMAND ${CMAKE_COMMAND} -DNM=${LTP_ARM_NM} -DIMAGE_DIR=${LTP_M4_DIR} -DEXCLUDE_REGEX=canary
    -P ${CMAKE_SOURCE_DIR}/cmake/CheckForbiddenSymbols.cmake)
add_test(NAME firmware.rules.check_detects_canary
  COMMAND ${CMAKE_COMMAND} -DNM=${LTP_ARM_NM} -DIMAGE_DIR=${LTP_M4_DIR}/tests/firmware/rules
    -DEXPECT_VIOLATION=ON -P ${CMAKE_SOURCE_DIR}/cmake/CheckForbiddenSymbols.cmake)
set_tests_properties(firmware.rules.no_heap_no_exceptions firmware.rules.check_detects_canary
  PROPERTIES LABELS "target;firmware;rules")
