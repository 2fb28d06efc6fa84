# ltp-dbc: the DBC file of the CAN protocol, generated from the codec's signal tables.
add_executable(ltp-dbc ltp_dbc.cpp)
target_link_libraries(ltp-dbc PRIVATE ltp_protocol ltp_host ltp_program_options)
ltp_project_warnings(ltp-dbc)

# The DBC files of the three configurations the docs name, in the build tree.
set(LTP_DBC_DIR ${CMAKE_BINARY_DIR}/dbc CACHE INTERNAL "")
add_custom_command(
  OUTPUT ${LTP_DBC_DIR}/ltp.dbc ${LTP_DBC_DIR}/ltp_dual_arm.dbc ${LTP_DBC_DIR}/ltp_classic.dbc
  COMMAND ${CMAKE_COMMAND} -E make_directory ${LTP_DBC_DIR}
  COMMAND ltp-dbc --profile fd --joints 7 --output ${LTP_DBC_DIR}/ltp.dbc
  COMMAND ltp-dbc --profile fd --joints 14 --output ${LTP_DBC_DIR}/ltp_dual_arm.dbc
  COMMAND ltp-dbc --profile classic --joints 7 --output ${LTP_DBC_DIR}/ltp_classic.dbc
  DEPENDS ltp-dbc
  COMMENT "Generating the protocol's DBC files")
add_custom_target(ltp_dbc_files ALL DEPENDS ${LTP_DBC_DIR}/ltp.dbc ${LTP_DBC_DIR}/ltp_dual_arm.dbc ${LTP_DBC_DIR}/ltp_classic.dbc)
