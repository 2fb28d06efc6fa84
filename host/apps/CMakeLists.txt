# Host programs. `ltp` is the command-line tool; each subcommand lives in its own
# ltp/cmd_<name>.cpp and registers itself (see ltp/command.hpp), so adding one touches no
# other file.
file(GLOB LTP_CLI_COMMAND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/ltp/cmd_*.cpp)
add_library(ltp_cli_commands OBJECT ltp/command.cpp ${LTP_CLI_COMMAND_SOURCES})
target_include_directories(ltp_cli_commands PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ltp_cli_commands PUBLIC ltp_firmware ltp_program_options $<TARGET_NAME_IF_EXISTS:ltp_host>
  $<TARGET_NAME_IF_EXISTS:ltp_identify> ltp_source_tree)
ltp_project_warnings(ltp_cli_commands)

add_executable(ltp ltp/main.cpp)
target_link_libraries(ltp PRIVATE ltp_cli_commands)
ltp_project_warnings(ltp)

# The `ltp` client commands of the daemon (cmd_daemon.cpp) use the control socket's client.
target_link_libraries(ltp_cli_commands PUBLIC ltp_daemon)

# ltpd: the daemon (needs the coordinator).
if(TARGET ltp_daemon_coordinator)
  add_executable(ltpd ltpd/main.cpp)
  target_link_libraries(ltpd PRIVATE ltp_daemon_coordinator ltp_can ltp_program_options)
  ltp_project_warnings(ltpd)
endif()

