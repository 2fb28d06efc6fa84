#!/usr/bin/env bash
# Installs every Debian package the project needs, only those missing. Safe to run repeatedly;
# the README's commands call it first. Needs root or sudo when something is missing.
set -euo pipefail

packages=(
  # build
  cmake ninja-build g++ pkg-config ccache
  # host libraries (and test-only reference: Orocos KDL)
  libeigen3-dev liburdfdom-dev liborocos-kdl-dev
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev
  # Cortex-M4 cross build and its test target
  gcc-arm-none-eabi libnewlib-arm-none-eabi libstdc++-arm-none-eabi-newlib qemu-system-arm
  # CAN protocol checks: DBC loading (canmatrix), candump log readers (python-can, can-utils),
  # and clang with libFuzzer for the decoders' fuzz targets
  python3-canmatrix python3-can can-utils clang libclang-rt-14-dev
  # simulation plant: robot, friction and operator parameters from YAML (errors name file:line)
  libyaml-cpp-dev
  # ltp-sim's plots (sim/plots/plot.py)
  python3-matplotlib
  # the VM with a real Linux CAN stack (tools/can-vm), for the SocketCAN tests
  qemu-system-x86 busybox-static cpio
)

missing=()
for p in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
  if [[ "$status" != "install ok installed" ]]; then
    missing+=("$p")
  fi
done

if [[ ${#missing[@]} -eq 0 ]]; then
  echo "setup-deps: all ${#packages[@]} packages present"
  exit 0
fi

echo "setup-deps: installing ${missing[*]}"
sudo=""
if [[ $(id -u) -ne 0 ]]; then
  if command -v sudo >/dev/null 2>&1; then sudo="sudo"; else
    echo "setup-deps: not root and no sudo; install these packages: ${missing[*]}" >&2
    exit 1
  fi
fi
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
