#!/usr/bin/env bash
# Runs a test script inside a small QEMU x86-64 VM that has a real Linux CAN stack (the build
# machines' kernel has none): Debian's kernel and its CAN modules (can, can-raw, can-dev, vcan),
# a busybox initramfs, and a vcan0 interface (MTU 72: CAN FD) brought up before the script runs.
#
#   run-in-vm.sh --work DIR --script FILE [--bin PROGRAM]... [--file SRC=DEST]... [--out DIR]
#                [--timeout SECONDS] [--memory MIB] [--smp CPUS]
#
#   --work     cache and scratch folder (the kernel package is downloaded there once)
#   --script   shell script run in the VM as /test/script.sh (busybox sh); its exit status is
#              this command's exit status
#   --bin      a host program to put in the VM's PATH, with the shared libraries ldd lists
#   --file     a file copied into the VM at DEST
#   --out      folder that receives what the script wrote to /out inside the VM
#   --smp      virtual processors (default 1; QEMU's multi-threaded TCG runs them in parallel)
#
# Programs are copied without their debug information (strip --strip-debug): a RelWithDebInfo
# build's programs are tens of MB each, and the guest kernel unpacks the initramfs in emulation.
#
# Exit status: the script's; 77 when the VM cannot be made here (no qemu-system-x86_64, no
# kernel package to be had), with the reason on stderr, so ctest reports the test as skipped,
# never as passed; 125 when the VM booted but the script's end was never seen.
set -euo pipefail

work="" script="" out="" timeout_s=300 memory_mib=512 smp=1
bins=() files=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --work) work=$2; shift 2 ;;
    --script) script=$2; shift 2 ;;
    --bin) bins+=("$2"); shift 2 ;;
    --file) files+=("$2"); shift 2 ;;
    --out) out=$2; shift 2 ;;
    --timeout) timeout_s=$2; shift 2 ;;
    --memory) memory_mib=$2; shift 2 ;;
    --smp) smp=$2; shift 2 ;;
    *) echo "run-in-vm: unknown option $1" >&2; exit 2 ;;
  esac
done
[[ -n "$work" && -n "$script" ]] || { echo "run-in-vm: --work and --script are required" >&2; exit 2; }
[[ -f "$script" ]] || { echo "run-in-vm: no script $script" >&2; exit 2; }

skip() { echo "run-in-vm: SKIPPED: $*" >&2; exit 77; }

command -v qemu-system-x86_64 >/dev/null || skip "qemu-system-x86_64 is not installed (Debian qemu-system-x86)"
busybox_bin=$(command -v busybox || true)
[[ -n "$busybox_bin" ]] || skip "busybox is not installed (Debian busybox-static)"
command -v cpio >/dev/null || skip "cpio is not installed"

mkdir -p "$work"
work=$(cd "$work" && pwd)

# ---- kernel: Debian's current 6.1 image, downloaded once into the work folder ----------------
kernel_dir="$work/kernel"
if [[ ! -f "$kernel_dir/ready" ]]; then
  rm -rf "$kernel_dir"
  mkdir -p "$kernel_dir"
  pkg=$(apt-cache depends linux-image-amd64 2>/dev/null | awk '/Depends: linux-image-[0-9]/ {print $2; exit}')
  [[ -n "$pkg" ]] || skip "apt-cache knows no linux-image-amd64 (run apt-get update)"
  (cd "$kernel_dir" && apt-get download "$pkg" >/dev/null 2>&1) || skip "cannot download $pkg"
  deb=$(ls "$kernel_dir"/linux-image-*.deb | head -n 1)
  dpkg-deb --fsys-tarfile "$deb" | tar -x -C "$kernel_dir" --wildcards './boot/vmlinuz-*' \
    './lib/modules/*/kernel/net/can/can.ko*' './lib/modules/*/kernel/net/can/can-raw.ko*' \
    './lib/modules/*/kernel/drivers/net/can/dev/can-dev.ko*' \
    './lib/modules/*/kernel/drivers/net/can/vcan.ko*'
  rm -f "$deb"
  touch "$kernel_dir/ready"
fi
vmlinuz=$(ls "$kernel_dir"/boot/vmlinuz-* | head -n 1)

# ---- initramfs -------------------------------------------------------------------------------
root="$work/root.$$"
rm -rf "$root"
trap 'rm -rf "$root" "$work/initrd.$$.gz"' EXIT
mkdir -p "$root"/{bin,sbin,lib,lib64,proc,sys,dev,tmp,out,test,modules,usr/bin,usr/sbin}
copy_with_libs() {  # copy_with_libs PROGRAM [DEST]: a program and every library ldd lists
  local prog=$1
  local dest=${2:-$root/usr/bin/$(basename "$prog")}
  rm -f "$dest"
  cp -L "$prog" "$dest"
  if command -v strip >/dev/null; then strip --strip-debug "$dest" 2>/dev/null || true; fi
  # A static program has no libraries (ldd then fails: not an error here).
  local libs
  libs=$(ldd "$prog" 2>/dev/null | grep -oE '/[^ ]+' || true)
  for lib in $libs; do
    [[ -f "$lib" ]] || continue
    mkdir -p "$root$(dirname "$lib")"
    cp -Ln "$lib" "$root$lib"
  done
}

copy_with_libs "$busybox_bin" "$root/bin/busybox"
for applet in $("$busybox_bin" --list); do
  [[ -e "$root/bin/$applet" ]] || ln -s busybox "$root/bin/$applet"
done

for m in can-dev can can-raw vcan; do
  f=$(find "$kernel_dir/lib/modules" -name "$m.ko*" | head -n 1)
  [[ -n "$f" ]] || skip "kernel package has no $m module"
  case "$f" in
    *.xz) xz -dc "$f" > "$root/modules/$m.ko" ;;
    *.zst) zstd -qdc "$f" > "$root/modules/$m.ko" ;;
    *) cp "$f" "$root/modules/$m.ko" ;;
  esac
done

copy_with_libs /usr/sbin/ip
for tool in candump cansend; do
  command -v $tool >/dev/null && copy_with_libs "$(command -v $tool)"
done
for b in ${bins[@]+"${bins[@]}"}; do
  [[ -x "$b" ]] || { echo "run-in-vm: --bin $b is not an executable" >&2; exit 2; }
  copy_with_libs "$b"
done
for spec in ${files[@]+"${files[@]}"}; do
  src=${spec%%=*} dst=${spec#*=}
  mkdir -p "$root$(dirname "$dst")"
  cp -L "$src" "$root$dst"
done
cp "$script" "$root/test/script.sh"

cat > "$root/init" <<'INIT'
#!/bin/sh
export PATH=/usr/bin:/usr/sbin:/bin:/sbin
mount -t proc proc /proc
mount -t sysfs sys /sys
mount -t devtmpfs dev /dev
mount -t tmpfs tmp /tmp
# vcan needs can-dev; can-raw needs can.
for m in can-dev can can-raw vcan; do insmod /modules/$m.ko || echo "insmod $m failed"; done
ip link add dev vcan0 type vcan && ip link set vcan0 mtu 72 && ip link set up vcan0
ip link set up lo
echo "LTP_VM_READY $(uname -r)"
cd /test
sh /test/script.sh
rc=$?
echo "LTP_VM_SCRIPT_EXIT $rc"
echo "LTP_VM_OUT_BEGIN"
tar -C /out -cf - . | gzip | base64
echo "LTP_VM_OUT_END"
poweroff -f
INIT
chmod +x "$root/init"
(cd "$root" && find . | cpio -o -H newc --quiet | gzip -1) > "$work/initrd.$$.gz"

# ---- boot ------------------------------------------------------------------------------------
console="$work/console.$$.raw"
set +e
timeout "$timeout_s" qemu-system-x86_64 -m "$memory_mib" -smp "$smp" -nographic -no-reboot -monitor none \
  -kernel "$vmlinuz" -initrd "$work/initrd.$$.gz" \
  -append "console=ttyS0 quiet loglevel=1 panic=-1" > "$console" 2>&1
qemu_rc=$?
set -e
# The whole console of the last run stays in the work folder for a post-mortem.
log="$work/last-console.log"
tr -d '\r' < "$console" > "$log"
rm -f "$console"
# The script's own output: everything between READY and the exit line.
sed -n '/LTP_VM_READY/,/^LTP_VM_SCRIPT_EXIT/p' "$log" | sed 's/^.*LTP_VM_READY/LTP_VM_READY/'

rc_line=$(grep -a '^LTP_VM_SCRIPT_EXIT ' "$log" | tail -n 1 || true)
if [[ -z "$rc_line" ]]; then
  echo "run-in-vm: the script's end was never seen (qemu exit $qemu_rc); console:" >&2
  tail -n 40 "$log" >&2
  exit 125
fi
if [[ -n "$out" ]]; then
  mkdir -p "$out"
  sed -n '/^LTP_VM_OUT_BEGIN/,/^LTP_VM_OUT_END/p' "$log" | sed '1d;$d' | base64 -d | tar -xzf - -C "$out"
fi
exit "${rc_line#LTP_VM_SCRIPT_EXIT }"
