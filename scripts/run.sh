#!/usr/bin/env bash
# The README's run command: the project's main job. Builds the simulator (ltp-sim) in the host
# tree and runs the default demo: a simulated YuMi arm with the joint firmware on every joint,
# the host coordinator and the timed virtual CAN bus, the operator's hand guiding the arm along
# a square in active lead-through while the demonstration is recorded. Extra arguments go to
# `ltp-sim run demo` (e.g. --duration 3, --seed 2); `build/host/bin/ltp-sim list` shows the
# other scenarios (the papers' figures).
set -euo pipefail
cd "$(dirname "$0")/.."

scripts/setup-deps.sh
cmake --preset host >/dev/null
cmake --build --preset host --target ltp-sim

exec build/host/bin/ltp-sim run demo --out build/ltp-sim-out/demo "$@"
