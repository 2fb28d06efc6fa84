# Portable firmware test programs: each is built for the host (run natively) and for the
# Cortex-M4 target (run under QEMU), and their OUT lines must match bit for bit.
set(LTP_PORTABLE_FIRMWARE_TESTS
  fx_vectors
  joint_vectors
  protocol_vectors
)
# Instruction-count benchmarks: target only, run under QEMU with -icount shift=0.
set(LTP_TARGET_BENCHMARKS
  fx_bench
  joint_bench
  protocol_bench
)
