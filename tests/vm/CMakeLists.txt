# Tests on a real Linux CAN stack, in a QEMU x86-64 VM (tools/can-vm/run-in-vm.sh), because the
# build machines' kernel has no CAN support. A test whose VM cannot be made here (no QEMU, no
# kernel package) reports itself skipped with the reason (exit 77), never passed.
if(NOT LTP_VM_TESTS)
  return()
endif()

set(LTP_CAN_VM ${CMAKE_SOURCE_DIR}/tools/can-vm/run-in-vm.sh)
set(LTP_CAN_VM_WORK ${CMAKE_BINARY_DIR}/vm)

add_test(NAME vm.socketcan_smoke
  COMMAND ${LTP_CAN_VM} --work ${LTP_CAN_VM_WORK} --out ${CMAKE_CURRENT_BINARY_DIR}/socketcan_smoke
    --script ${CMAKE_CURRENT_SOURCE_DIR}/socketcan_smoke.sh)
# The VM tests share the work folder (kernel cache, initramfs): one at a time.
set_tests_properties(vm.socketcan_smoke PROPERTIES LABELS "vm" TIMEOUT 300 SKIP_RETURN_CODE 77
  RESOURCE_LOCK can_vm)

# ltpd and ltp-joint-sim on vcan0 (tests/vm/daemon_vcan.sh): teach with the simulated hand,
# save, replay to the taught end point, missing joint and rearm, kill -9 while recording, and
# candump's log of the bus checked for identifiers and rates. About 1.5 to 3.5 minutes of one
# core (the VM emulates the processor), run alone (below). Budget 720 s in the VM, 750 s for ctest: since the arm follows the hand better (18 Dec:
# presliding friction, designed observer gains) the test's fixed 6 N push teaches up to 1.3 rad
# instead of 0.6, and its replay, slowed to the joints' limits, was planned at 111 s in one run
# (30 s before). The recording lasts as long as the script waits for the arm's own clock, so a
# slow emulated VM makes it longer: on 19 Dec one run recorded 49 s (36 s in the run before),
# its replay was planned at 147 s, and the script ran into the 480 s budget it had then. Most
# runs take 90 to 200 s.
if(TARGET ltpd AND TARGET ltp-joint-sim AND TARGET ltp)
  add_test(NAME vm.daemon_vcan
    COMMAND ${LTP_CAN_VM} --work ${LTP_CAN_VM_WORK} --out ${CMAKE_CURRENT_BINARY_DIR}/daemon_vcan --timeout 720
      --smp 2
      --script ${CMAKE_CURRENT_SOURCE_DIR}/daemon_vcan.sh
      --bin $<TARGET_FILE:ltpd> --bin $<TARGET_FILE:ltp> --bin $<TARGET_FILE:ltp-joint-sim>
      --file ${CMAKE_SOURCE_DIR}/models/yumi_arm/yumi_arm.yaml=/test/models/yumi_arm/yumi_arm.yaml
      --file ${CMAKE_SOURCE_DIR}/models/yumi_arm/yumi_arm.urdf=/test/models/yumi_arm/yumi_arm.urdf
      --file ${CMAKE_CURRENT_SOURCE_DIR}/daemon_plant.yaml=/test/daemon_plant.yaml)
  # RUN_SERIAL: the simulated arm in the emulated VM needs most of a host core to keep up with
  # the wall clock; beside the other tests (19 Dec, an ASan build beside it) its joints' states
  # went missing for 250 ms at a time and the parameter checks restarted 14 times. Two virtual
  # processors (--smp 2, multi-threaded TCG on the two host cores the serial test leaves free):
  # with one, the simulated boards, ltpd and the full candump of step 3 shared one emulated
  # processor, and on 20 Dec two runs of five saw the boards answer only 84 % and 78 % of the
  # Syncs in that window (every board alike: the simulator late, its older states superseded).
  set_tests_properties(vm.daemon_vcan PROPERTIES LABELS "vm;daemon" TIMEOUT 750 SKIP_RETURN_CODE 77
    RESOURCE_LOCK can_vm RUN_SERIAL TRUE)
endif()
