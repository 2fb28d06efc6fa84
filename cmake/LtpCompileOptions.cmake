# Compile options shared by every target of the project.
#
# ltp_project_warnings(<target>): warnings on, treated as errors, for the project's own code.
# ltp_firmware_rules(<target>):   the firmware's language rules (no exceptions, no RTTI, no
#                                 thread-safe statics) plus the stricter warnings firmware code is
#                                 held to. Applied to firmware libraries on every build, host or
#                                 target, so code that would not build for a board builds nowhere.
#                                 (The Cortex-M4 toolchain file also sets the language rules for
#                                 everything in that tree.) Host code that links a firmware
#                                 library keeps exceptions for itself.

set(LTP_COMMON_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wcast-align
    -Wdouble-promotion -Wformat=2 -Werror)
set(LTP_CXX_WARNINGS -Wnon-virtual-dtor -Wold-style-cast)

function(ltp_project_warnings target)
  target_compile_options(${target} PRIVATE
    $<$<COMPILE_LANGUAGE:C,CXX>:${LTP_COMMON_WARNINGS}>
    $<$<COMPILE_LANGUAGE:CXX>:${LTP_CXX_WARNINGS}>)
endfunction()

set(LTP_FIRMWARE_CXX_FLAGS -fno-exceptions -fno-rtti -fno-threadsafe-statics)

function(ltp_firmware_rules target)
  ltp_project_warnings(${target})
  target_compile_options(${target} PRIVATE
    $<$<COMPILE_LANGUAGE:CXX>:${LTP_FIRMWARE_CXX_FLAGS} -Wconversion -Wsign-conversion>)
endfunction()
