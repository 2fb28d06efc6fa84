# Portable firmware test programs, built in whichever tree includes this directory:
#   host tree:       native executables  fwtest_<name>
#   Cortex-M4 tree:  QEMU images         fwtest_<name>.elf  (and fwbench_<name>.elf)

add_library(ltp_fwtest_support STATIC support/report.cpp)
target_include_directories(ltp_fwtest_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ltp_fwtest_support PUBLIC ltp_board_interface)
ltp_firmware_rules(ltp_fwtest_support)

foreach(name IN LISTS LTP_PORTABLE_FIRMWARE_TESTS)
  add_executable(fwtest_${name} ${name}.cpp)
  target_link_libraries(fwtest_${name} PRIVATE ltp_fwtest_support ltp_fx ltp_firmware)
  ltp_firmware_rules(fwtest_${name})
  if(CMAKE_CROSSCOMPILING)
    ltp_qemu_image(fwtest_${name})
  else()
    target_link_libraries(fwtest_${name} PRIVATE ltp_board_host)
  endif()
endforeach()

if(CMAKE_CROSSCOMPILING)
  foreach(name IN LISTS LTP_TARGET_BENCHMARKS)
    add_executable(fwbench_${name} ${name}.cpp)
    target_link_libraries(fwbench_${name} PRIVATE ltp_fwtest_support ltp_fx ltp_firmware)
    ltp_firmware_rules(fwbench_${name})
    ltp_qemu_image(fwbench_${name})
  endforeach()
endif()
