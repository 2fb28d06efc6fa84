# Boards: what ties the firmware to a place it runs.
#   host/             the host build (firmware test programs on the host, simulation)
#   qemu-mps2-an386/  Cortex-M4 test target under QEMU (semihosting, instruction counter)
#   stm32g474/        a real controller board: flashable joint firmware over FDCAN

add_library(ltp_board_interface INTERFACE)
target_include_directories(ltp_board_interface INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)

if(CMAKE_CROSSCOMPILING)
  add_subdirectory(qemu-mps2-an386)
endif()
# The STM32G474 board builds its images in the Cortex-M4 tree and its register-level unit tests
# in the host tree; its CMakeLists tells the two apart.
add_subdirectory(stm32g474)
if(NOT CMAKE_CROSSCOMPILING)
  add_library(ltp_board_host STATIC host/console_host.cpp)
  target_link_libraries(ltp_board_host PUBLIC ltp_board_interface)
  ltp_project_warnings(ltp_board_host)
endif()
