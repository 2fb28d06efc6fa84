# Host tree, with LTP_TARGET_TESTS: checks of the STM32G474 joint image built in the nested
# Cortex-M4 tree (cmake/LtpTargetTests.cmake builds it). Included from tests/board/.
#   board.stm32g474.image_size          fits 512 KiB flash (code in bank 1) / 128 KiB SRAM;
#                                       .bin, .hex, .map produced; sizes printed
#   board.stm32g474.vector_table        the vector table against RM0440's interrupt positions
#   board.stm32g474.stack               worst-case stack of every interrupt path, bounded
#   board.stm32g474.stack_check_*       the stack check fails when it must (a bound too small,
#                                       an indirect call it cannot resolve)
#   board.stm32g474.bench.tick          instructions of the control tick's computation under
#                                       QEMU, run twice, identical figures
# The image is also covered by firmware.rules.no_heap_no_exceptions (every *.elf of the tree).
find_program(LTP_ARM_SIZE arm-none-eabi-size REQUIRED)
find_program(LTP_ARM_OBJDUMP arm-none-eabi-objdump REQUIRED)
find_program(LTP_ARM_NM_STM32 arm-none-eabi-nm REQUIRED)
find_package(Python3 REQUIRED COMPONENTS Interpreter)

set(stm32_tree ${CMAKE_BINARY_DIR}/cortex-m4)
set(stm32_elf ${stm32_tree}/board/stm32g474/ltp_joint_stm32g474.elf)
set(stm32_stack_tool ${CMAKE_SOURCE_DIR}/board/stm32g474/tools/stack_usage.py)

# The vector table: at the boot address, 16 + 102 entries, each used interrupt's handler at its
# RM0440 position, every other entry the unexpected-interrupt fault handler.
find_program(LTP_ARM_OBJCOPY arm-none-eabi-objcopy REQUIRED)
add_test(NAME board.stm32g474.vector_table
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/board/stm32g474/tools/check_vector_table.py
    --elf ${stm32_elf} --objcopy ${LTP_ARM_OBJCOPY} --nm ${LTP_ARM_NM_STM32}
    --irq 21=fdcan1_it0_handler --irq 22=fdcan1_it1_handler --irq 54=tim6_dac_handler)
set_tests_properties(board.stm32g474.vector_table PROPERTIES LABELS "target;board" TIMEOUT 60)

add_test(NAME board.stm32g474.image_size
  COMMAND ${CMAKE_COMMAND} -DSIZE=${LTP_ARM_SIZE} -DNM=${LTP_ARM_NM_STM32} -DIMAGE=${stm32_elf}
    -P ${CMAKE_SOURCE_DIR}/cmake/Stm32ImageSize.cmake)

# Interrupt paths and their bounds (bytes): the control tick (its deepest path is the
# parameter server's block apply; JointModule::tick inside it is bounded on its own at 512 B,
# the firmware's footprint rule), the FDCAN receive and status lines, the
# fault handlers (one level; the NMI another, as it preempts a HardFault), and thread mode
# (reset -> main). Static constructors (_GLOBAL__sub_I_*) are
# the reset handler's only indirect calls; the parameter server's are the node's three block
# callbacks.
set(stm32_stack_args
  --elf ${stm32_elf} --objdump ${LTP_ARM_OBJDUMP} --nm ${LTP_ARM_NM_STM32} --ci-dir ${stm32_tree}
  --entry reset_handler=1536@thread
  --entry tim6_dac_handler=1280@6
  --entry _ZN3ltp5joint11JointModule4tickERKNS0_11BoardInputsE=512@sub
  --entry fdcan1_it0_handler=384@4
  --entry fdcan1_it1_handler=128@8
  --entry nmi_handler=128@nmi --entry hard_fault_handler=128@fault
  --entry mem_manage_handler=128@fault --entry bus_fault_handler=128@fault
  --entry usage_fault_handler=128@fault --entry unexpected_interrupt=128@fault
  --indirect "^reset_handler$=^_GLOBAL__sub_I_")
set(stm32_parameter_rule
  --indirect "ParameterServer::handle=JointNode::(serialize_block|apply_block|write_allowed)")
add_test(NAME board.stm32g474.stack
  COMMAND ${Python3_EXECUTABLE} ${stm32_stack_tool} ${stm32_stack_args} ${stm32_parameter_rule}
    --report ${CMAKE_BINARY_DIR}/bench/stm32g474_stack.txt)
add_test(NAME board.stm32g474.stack_check_detects_exceeded_bound
  COMMAND ${Python3_EXECUTABLE} ${stm32_stack_tool} ${stm32_stack_args} ${stm32_parameter_rule}
    --entry tim6_dac_handler=64@6 --expect-failure "EXCEEDS BOUND")
add_test(NAME board.stm32g474.stack_check_detects_unresolved_indirect_call
  COMMAND ${Python3_EXECUTABLE} ${stm32_stack_tool} ${stm32_stack_args}
    --expect-failure "indirect call with no --indirect rule")
set_tests_properties(board.stm32g474.image_size board.stm32g474.stack
  board.stm32g474.stack_check_detects_exceeded_bound board.stm32g474.stack_check_detects_unresolved_indirect_call
  PROPERTIES LABELS "target;board" TIMEOUT 120)

# The tick benchmark runs under QEMU with the options cmake/LtpTargetTests.cmake defines for
# every target test; that file is included after tests/board, so the registration is deferred
# to the end of tests/ where its variables exist.
function(stm32_register_tick_benchmark)
  add_test(NAME board.stm32g474.bench.tick
    COMMAND ${CMAKE_COMMAND}
      -DQEMU=${LTP_QEMU_ARM} "-DQEMU_ARGS=${LTP_QEMU_ARGS}|-icount|shift=0"
      -DIMAGE=${CMAKE_BINARY_DIR}/cortex-m4/board/stm32g474/stm32bench_tick.elf
      -DREPORT=${CMAKE_BINARY_DIR}/bench/stm32g474_tick.txt
      -P ${CMAKE_SOURCE_DIR}/cmake/RunTargetBenchmark.cmake)
  set_tests_properties(board.stm32g474.bench.tick PROPERTIES LABELS "target;board;bench" TIMEOUT 300)
endfunction()
cmake_language(DEFER DIRECTORY ${CMAKE_SOURCE_DIR}/tests CALL stm32_register_tick_benchmark)
