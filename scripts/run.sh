#!/usr/bin/env bash
# The README's run command: the project's main job. Builds the host tree and runs the default
# demo of the simulator (ltp-sim run demo) once the simulator exists.
set -euo pipefail
cd "$(dirname "$0")/.."

scripts/setup-deps.sh
cmake --preset host >/dev/null
cmake --build --preset host

sim=build/host/sim/ltp-sim
if [[ -x "$sim" ]]; then
  exec "$sim" run demo "$@"
fi
cat <<TXT

Built: the firmware's fixed-point core, its Cortex-M4 test target and the test suite.
Not there yet: the simulator (ltp-sim) that this command will run, the joint firmware module,
the host model and control, the CAN protocol and the daemon. See docs/architecture.md for the
plan and 'issues' for the open work. Nothing was simulated, so no result is shown.
TXT
exit 2
