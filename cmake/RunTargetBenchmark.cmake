# Runs an instruction-count benchmark under QEMU (-icount shift=0) twice; both runs must pass
# and print identical BENCH lines (the count is deterministic). Writes the figures to REPORT.
#   cmake -DQEMU=... -DQEMU_ARGS=... -DIMAGE=x.elf -DREPORT=out.txt -P RunTargetBenchmark.cmake
cmake_minimum_required(VERSION 3.25)
string(REPLACE "|" ";" QEMU_ARGS "${QEMU_ARGS}")

if(NOT EXISTS "${IMAGE}")
  message(FATAL_ERROR "benchmark image ${IMAGE} does not exist (was the Cortex-M4 tree built?)")
endif()

set(runs "")
foreach(run 1 2)
  execute_process(COMMAND ${QEMU} ${QEMU_ARGS} -kernel ${IMAGE}
    OUTPUT_VARIABLE out ERROR_VARIABLE err RESULT_VARIABLE rc TIMEOUT 240)
  message("---- run ${run}, exit ${rc}\n${out}${err}")
  if(NOT rc EQUAL 0 OR NOT out MATCHES "RESULT passed")
    message(FATAL_ERROR "benchmark run ${run} failed (exit ${rc})")
  endif()
  string(REGEX MATCHALL "BENCH [^\n]*" lines "${out}")
  if(NOT lines)
    message(FATAL_ERROR "benchmark printed no BENCH line")
  endif()
  list(APPEND runs "${lines}")
  set(last_out "${out}")
  set(lines_${run} "${lines}")
endforeach()
if(NOT lines_1 STREQUAL lines_2)
  message(FATAL_ERROR "instruction counts differ between two runs:\n${lines_1}\n${lines_2}")
endif()
get_filename_component(dir "${REPORT}" DIRECTORY)
file(MAKE_DIRECTORY "${dir}")
file(WRITE "${REPORT}" "${last_out}")
message("deterministic: both runs printed the same figures; written to ${REPORT}")
