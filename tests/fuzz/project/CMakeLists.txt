# The fuzz targets, built with clang's libFuzzer, AddressSanitizer and UndefinedBehaviorSanitizer.
# A project of its own (the main tree uses gcc); tests/fuzz/CMakeLists.txt builds it as an
# ExternalProject with CMAKE_CXX_COMPILER=clang++. It compiles the firmware sources it fuzzes
# directly from the source tree (LTP_SOURCE_DIR), instrumented.
cmake_minimum_required(VERSION 3.25)
project(ltp_fuzz LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

if(NOT LTP_SOURCE_DIR)
  message(FATAL_ERROR "LTP_SOURCE_DIR must name the ltp source tree")
endif()
include(${LTP_SOURCE_DIR}/cmake/LtpCompileOptions.cmake)

set(sanitizers -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
set(fw ${LTP_SOURCE_DIR}/firmware)
add_library(ltp_fuzz_firmware STATIC
  ${fw}/crc/src/crc32.cpp
  ${fw}/crc/src/crc8.cpp
  ${fw}/protocol/src/bit_timing.cpp ${fw}/protocol/src/bus_budget.cpp ${fw}/protocol/src/fields.cpp
  ${fw}/protocol/src/links.cpp ${fw}/protocol/src/messages.cpp ${fw}/protocol/src/parameters.cpp
  ${fw}/joint/src/parameters.cpp ${fw}/joint/src/derived_constants.cpp ${fw}/joint/src/joint_module.cpp
  ${fw}/node/src/joint_node.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/../fuzz_support.cpp)
target_include_directories(ltp_fuzz_firmware PUBLIC
  ${fw}/fx/include ${fw}/crc/include ${fw}/protocol/include ${fw}/joint/include ${fw}/node/include
  ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_compile_options(ltp_fuzz_firmware PUBLIC ${sanitizers} -fsanitize=fuzzer-no-link)
ltp_firmware_rules(ltp_fuzz_firmware)

function(ltp_fuzz_target name source)
  add_executable(${name} ${CMAKE_CURRENT_SOURCE_DIR}/../${source})
  target_link_libraries(${name} PRIVATE ltp_fuzz_firmware)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE ${sanitizers} -fsanitize=fuzzer)
  ltp_project_warnings(${name})
  if(ARGN)
    target_compile_definitions(${name} PRIVATE ${ARGN})
  endif()
endfunction()

# Keep this list in step with LTP_FUZZ_TARGETS in tests/fuzz/CMakeLists.txt.
ltp_fuzz_target(fuzz_decode_emergency_stop decoders_fuzz.cpp LTP_FUZZ_DECODER=1)
ltp_fuzz_target(fuzz_decode_fault_report decoders_fuzz.cpp LTP_FUZZ_DECODER=2)
ltp_fuzz_target(fuzz_decode_mode_command decoders_fuzz.cpp LTP_FUZZ_DECODER=3)
ltp_fuzz_target(fuzz_decode_sync decoders_fuzz.cpp LTP_FUZZ_DECODER=4)
ltp_fuzz_target(fuzz_decode_state decoders_fuzz.cpp LTP_FUZZ_DECODER=5)
ltp_fuzz_target(fuzz_decode_fd_reference decoders_fuzz.cpp LTP_FUZZ_DECODER=6)
ltp_fuzz_target(fuzz_decode_parameter_request decoders_fuzz.cpp LTP_FUZZ_DECODER=7)
ltp_fuzz_target(fuzz_decode_parameter_response decoders_fuzz.cpp LTP_FUZZ_DECODER=8)
ltp_fuzz_target(fuzz_links links_fuzz.cpp)
ltp_fuzz_target(fuzz_joint_node node_fuzz.cpp)
ltp_fuzz_target(fuzz_bit_timing bit_timing_fuzz.cpp)
# The demonstration file reader (host code, not firmware: no firmware rules for it).
# Its CRC is built without coverage feedback: a straight loop with nothing for the fuzzer to
# learn, which took two thirds of every execution instrumented (perf, 20 Dec).
add_library(ltp_fuzz_crc32_uninstrumented STATIC ${fw}/crc/src/crc32.cpp)
target_include_directories(ltp_fuzz_crc32_uninstrumented PUBLIC ${fw}/crc/include)
target_compile_options(ltp_fuzz_crc32_uninstrumented PRIVATE ${sanitizers})
add_executable(fuzz_recording_reader ${CMAKE_CURRENT_SOURCE_DIR}/../recording_fuzz.cpp ${LTP_SOURCE_DIR}/host/teach/src/recording_file.cpp)
target_include_directories(fuzz_recording_reader PRIVATE ${LTP_SOURCE_DIR}/host/teach/include ${fw}/crc/include)
target_link_libraries(fuzz_recording_reader PRIVATE ltp_fuzz_crc32_uninstrumented)
target_compile_options(fuzz_recording_reader PRIVATE ${sanitizers} -fsanitize=fuzzer)
target_link_options(fuzz_recording_reader PRIVATE ${sanitizers} -fsanitize=fuzzer)

# The robot loaders (host code): the URDF and the project config, each from the bundled YuMi
# files edited by the fuzzer. Linked against Debian's urdfdom and yaml-cpp (built with gcc: same
# libstdc++), which are not instrumented; the loaders' own code is.
find_package(PkgConfig REQUIRED)
pkg_check_modules(URDFDOM REQUIRED IMPORTED_TARGET urdfdom)
find_package(yaml-cpp REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
# The loaders are compiled once for both targets (they were compiled per target, 140 s of a
# fresh clone's build), and the models folder comes from the generated source_tree.cpp rather
# than a define (ltp/source_tree.hpp says why).
set(LTP_SOURCE_TREE_ROOT ${LTP_SOURCE_DIR})
configure_file(${LTP_SOURCE_DIR}/tools/common/src/source_tree.cpp.in
  ${CMAKE_CURRENT_BINARY_DIR}/generated/source_tree.cpp @ONLY)
add_library(ltp_fuzz_loaders STATIC ${LTP_SOURCE_DIR}/host/src/model_loader.cpp
  ${LTP_SOURCE_DIR}/host/src/model.cpp ${CMAKE_CURRENT_BINARY_DIR}/generated/source_tree.cpp)
target_include_directories(ltp_fuzz_loaders PUBLIC ${LTP_SOURCE_DIR}/host/include ${LTP_SOURCE_DIR}/host/yaml/include
  ${fw}/fx/include ${fw}/joint/include ${fw}/protocol/include ${LTP_SOURCE_DIR}/tools/common/include)
target_link_libraries(ltp_fuzz_loaders PUBLIC PkgConfig::URDFDOM yaml-cpp Eigen3::Eigen)
target_compile_options(ltp_fuzz_loaders PRIVATE ${sanitizers} -fsanitize=fuzzer-no-link)
foreach(loader 1 2)
  if(loader EQUAL 1)
    set(name fuzz_urdf_loader)
  else()
    set(name fuzz_config_loader)
  endif()
  add_executable(${name} ${CMAKE_CURRENT_SOURCE_DIR}/../robot_loader_fuzz.cpp)
  target_link_libraries(${name} PRIVATE ltp_fuzz_loaders)
  target_compile_definitions(${name} PRIVATE LTP_FUZZ_LOADER=${loader})
  target_compile_options(${name} PRIVATE ${sanitizers} -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE ${sanitizers} -fsanitize=fuzzer)
endforeach()
