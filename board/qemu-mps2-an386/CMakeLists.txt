# Cortex-M4 test target: QEMU's mps2-an386 machine. Startup, linker script, semihosting console
# and the SysTick instruction counter. Test images link ltp_board_qemu and get linked with
# ltp_target_image() so every image gets the same script, map file and checks.

add_library(ltp_board_qemu STATIC startup.cpp semihosting.cpp instruction_counter.cpp)
target_include_directories(ltp_board_qemu PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ltp_board_qemu PUBLIC ltp_board_interface)
ltp_firmware_rules(ltp_board_qemu)
# The reset handler calls main(), which ISO C++ reserves to the hosted runtime (-Wpedantic).
set_source_files_properties(startup.cpp PROPERTIES COMPILE_OPTIONS -Wno-pedantic)

set(LTP_QEMU_LINKER_SCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/mps2_an386.ld CACHE INTERNAL "")

# ltp_qemu_image(<target>): make <target> an image for the QEMU test target.
function(ltp_qemu_image target)
  set_target_properties(${target} PROPERTIES SUFFIX ".elf")
  target_link_libraries(${target} PRIVATE ltp_board_qemu)
  # The whole board library is kept (the vector table and startup are reached from no call).
  target_link_options(${target} PRIVATE -T${LTP_QEMU_LINKER_SCRIPT}
    -Wl,--whole-archive $<TARGET_FILE:ltp_board_qemu> -Wl,--no-whole-archive
    -Wl,-Map=$<TARGET_FILE_DIR:${target}>/${target}.map)
  set_property(TARGET ${target} APPEND PROPERTY LINK_DEPENDS ${LTP_QEMU_LINKER_SCRIPT})
  add_custom_command(TARGET ${target} POST_BUILD
    COMMAND ${CMAKE_SIZE} $<TARGET_FILE:${target}> > $<TARGET_FILE_DIR:${target}>/${target}.size.txt
    VERBATIM)
endfunction()
