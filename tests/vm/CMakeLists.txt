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
