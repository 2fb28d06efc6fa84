# Cross toolchain: Cortex-M4F (ARMv7E-M, Thumb-2, single-precision FPU, hard-float ABI) with
# Debian's arm-none-eabi-gcc and newlib. Everything built in this tree is firmware, so the
# firmware language rules (no exceptions, no RTTI) are set globally here.
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR cortex-m4)

set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
set(CMAKE_ASM_COMPILER arm-none-eabi-gcc)
set(CMAKE_OBJCOPY arm-none-eabi-objcopy CACHE FILEPATH "objcopy")
set(CMAKE_SIZE arm-none-eabi-size CACHE FILEPATH "size")
set(CMAKE_NM arm-none-eabi-nm CACHE FILEPATH "nm")

# No OS to run a test executable during configuration: try_compile builds a static library.
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

set(LTP_CPU_FLAGS "-mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16")
set(CMAKE_C_FLAGS_INIT "${LTP_CPU_FLAGS} -ffunction-sections -fdata-sections -fstack-usage")
# -Wno-psabi: GCC notes on every by-value fx::Q argument that its passing changed in GCC 7.1;
# the whole image is built by one compiler, so the note is noise (25 of them per build).
set(CMAKE_CXX_FLAGS_INIT
    "${LTP_CPU_FLAGS} -ffunction-sections -fdata-sections -fstack-usage -fno-exceptions -fno-rtti -fno-threadsafe-statics -fno-use-cxa-atexit -Wno-psabi")
set(CMAKE_ASM_FLAGS_INIT "${LTP_CPU_FLAGS}")
# nano newlib for memcpy/memset only; no start files (the board provides its own startup).
set(CMAKE_EXE_LINKER_FLAGS_INIT "${LTP_CPU_FLAGS} -nostartfiles --specs=nano.specs -Wl,--gc-sections")

set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)

# -O2 rather than CMake's default -O3: smaller code and fewer surprises in worst-case timing.
# (Cache entries made here come before CMake's defaults, which then do not override them.)
set(CMAKE_C_FLAGS_RELEASE "-O2 -DNDEBUG" CACHE STRING "C flags, Release")
set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DNDEBUG" CACHE STRING "C++ flags, Release")
