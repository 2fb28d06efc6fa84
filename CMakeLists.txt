# Sensorless lead-through programming stack: top-level build.
#
# One source tree, two kinds of build tree:
#   * a host tree (presets `host`, `asan`): host library, simulator, tools, all host tests, and,
#     unless LTP_TARGET_TESTS is OFF, a nested Cortex-M4 tree whose images are run under QEMU
#     by this tree's ctest (see cmake/LtpTargetTests.cmake);
#   * a Cortex-M4 tree (preset `cortex-m4`, toolchain cmake/toolchain-arm-none-eabi-cortex-m4.cmake):
#     the firmware and board images only.
cmake_minimum_required(VERSION 3.25)
project(ltp VERSION 0.1.0 DESCRIPTION "Sensorless lead-through programming" LANGUAGES C CXX ASM)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# --help, -h and --version alike in every program (tools/common/include/ltp/program_options.hpp).
add_library(ltp_program_options INTERFACE)
target_include_directories(ltp_program_options INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/tools/common/include)
target_compile_definitions(ltp_program_options INTERFACE LTP_VERSION="${PROJECT_VERSION}")

# ccache, when installed (scripts/setup-deps.sh installs it), for the host trees: the README's
# test command builds two of them from scratch on every clone, and scripts/test.sh points
# ccache's base directory at the clone, so a second clone of the same commit compiles almost
# nothing. Not for the Cortex-M4 tree: its footprint test reads the compiler's -fstack-usage and
# -fcallgraph-info files, which a cache hit would not write.
option(LTP_CCACHE "Compile the host trees through ccache when it is installed" ON)
find_program(LTP_CCACHE_PROGRAM ccache)
if(LTP_CCACHE AND LTP_CCACHE_PROGRAM AND NOT CMAKE_CROSSCOMPILING)
  set(CMAKE_C_COMPILER_LAUNCHER ${LTP_CCACHE_PROGRAM})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${LTP_CCACHE_PROGRAM})
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(LtpCompileOptions)

# The list of portable firmware test programs (built for the host and for the target).
include(tests/firmware/portable/programs.cmake)

add_subdirectory(firmware)
add_subdirectory(board)

if(CMAKE_CROSSCOMPILING)
  # Cortex-M4 tree: test images for QEMU and flashable board images.
  add_subdirectory(tests/firmware/portable)
  add_subdirectory(tests/firmware/rules)
else()
  # Host programs (ltp, ltpd, ltp-sim, ...) land in one place: build/<preset>/bin.
  set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
  # The source tree's paths for programs and tests that read its files (ltp/source_tree.hpp).
  set(LTP_SOURCE_TREE_ROOT ${PROJECT_SOURCE_DIR})
  configure_file(tools/common/src/source_tree.cpp.in ${CMAKE_BINARY_DIR}/generated/source_tree.cpp @ONLY)
  add_library(ltp_source_tree STATIC ${CMAKE_BINARY_DIR}/generated/source_tree.cpp)
  target_include_directories(ltp_source_tree PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/tools/common/include)
  option(LTP_BUILD_TESTS "Build the test suite" ON)
  option(LTP_TARGET_TESTS "Build Cortex-M4 test images and run them under QEMU from ctest" ON)
  option(LTP_VM_TESTS "Run the SocketCAN tests in a QEMU x86-64 VM (tools/can-vm)" ON)
  if(LTP_BUILD_TESTS)
    enable_testing()
  endif()
  add_subdirectory(host)
  add_subdirectory(sim)
  add_subdirectory(tools/protocol)
  if(LTP_BUILD_TESTS)
    add_subdirectory(tests)
  endif()
endif()
