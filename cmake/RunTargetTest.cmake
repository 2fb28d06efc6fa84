# Runs a portable firmware test program on the Cortex-M4 target under QEMU and natively on the
# host, then requires (1) both to pass and (2) their OUT lines to be identical, bit for bit.
#   cmake -DQEMU=... -DQEMU_ARGS=... -DIMAGE=x.elf -DHOST_EXE=x -P RunTargetTest.cmake
cmake_minimum_required(VERSION 3.25)
string(REPLACE "|" ";" QEMU_ARGS "${QEMU_ARGS}")

if(NOT EXISTS "${IMAGE}")
  message(FATAL_ERROR "target image ${IMAGE} does not exist (was the Cortex-M4 tree built?)")
endif()

execute_process(COMMAND ${QEMU} ${QEMU_ARGS} -kernel ${IMAGE}
  OUTPUT_VARIABLE target_out ERROR_VARIABLE target_err RESULT_VARIABLE target_rc TIMEOUT 240)
execute_process(COMMAND ${HOST_EXE}
  OUTPUT_VARIABLE host_out ERROR_VARIABLE host_err RESULT_VARIABLE host_rc TIMEOUT 240)

message("---- target (${IMAGE}), exit ${target_rc}\n${target_out}${target_err}")
message("---- host (${HOST_EXE}), exit ${host_rc}\n${host_out}${host_err}")

if(NOT target_out MATCHES "PLATFORM cortex-m4-qemu-mps2-an386")
  message(FATAL_ERROR "the target run did not report the Cortex-M4 platform: it did not run there")
endif()
if(NOT target_rc EQUAL 0 OR NOT target_out MATCHES "RESULT passed")
  message(FATAL_ERROR "target run failed (exit ${target_rc})")
endif()
if(NOT host_rc EQUAL 0 OR NOT host_out MATCHES "RESULT passed")
  message(FATAL_ERROR "host run failed (exit ${host_rc})")
endif()

string(REGEX MATCHALL "OUT [^\n]*" target_streams "${target_out}")
string(REGEX MATCHALL "OUT [^\n]*" host_streams "${host_out}")
list(LENGTH target_streams n)
if(n EQUAL 0)
  message(FATAL_ERROR "no OUT lines: nothing to compare")
endif()
if(NOT target_streams STREQUAL host_streams)
  message(FATAL_ERROR "target and host outputs differ:\n target: ${target_streams}\n host:   ${host_streams}")
endif()
message("bit-identical: ${n} output streams equal on host and Cortex-M4")
