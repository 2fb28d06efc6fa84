# The joint firmware: portable C++ with no OS, no heap, no exceptions, no RTTI. Every library
# here is built with ltp_firmware_rules, on the host as on the target. One folder a module:
#   fx/        fixed-point numeric core (header-only)
#   crc/       the one CRC-32 of the project (CAN parameter transfer, flash, demonstration files)
#   protocol/  the CAN frame codec, shared with the host
#   joint/     the per-joint module: friction, dither, observers, PD, modes, watchdog

add_library(ltp_fx INTERFACE)
target_include_directories(ltp_fx INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/fx/include)
target_compile_features(ltp_fx INTERFACE cxx_std_20)

# The whole firmware as one library for whoever links it (test programs, boards, host, sim).
# Each module's CMakeLists adds itself: target_link_libraries(ltp_firmware INTERFACE ltp_<module>).
add_library(ltp_firmware INTERFACE)
target_link_libraries(ltp_firmware INTERFACE ltp_fx)

add_library(ltp_crc STATIC crc/src/crc32.cpp crc/src/crc8.cpp)
target_include_directories(ltp_crc PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/crc/include)
ltp_firmware_rules(ltp_crc)
target_link_libraries(ltp_firmware INTERFACE ltp_crc)

add_subdirectory(protocol)
add_subdirectory(joint)
add_subdirectory(node)
