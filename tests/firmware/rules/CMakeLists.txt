# Cortex-M4 tree only: the canary image for the forbidden-symbol check. Built with exceptions
# and linked against newlib's heap and libstdc++ on purpose (see the source).
add_executable(canary_heap_and_exceptions canary_heap_and_exceptions.cpp)
target_compile_options(canary_heap_and_exceptions PRIVATE -fexceptions)
set_target_properties(canary_heap_and_exceptions PROPERTIES SUFFIX ".elf")
target_link_options(canary_heap_and_exceptions PRIVATE --specs=nosys.specs
  -T${LTP_QEMU_LINKER_SCRIPT} -Wl,--defsym=end=_bss_end -Wl,--defsym=__dso_handle=0)
target_link_libraries(canary_heap_and_exceptions PRIVATE ltp_board_qemu stdc++ supc++)
