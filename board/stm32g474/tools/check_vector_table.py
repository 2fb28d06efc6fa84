#!/usr/bin/env python3
"""Checks the STM32G474 image's vector table against what the board uses (RM0440 NVIC table).

Reads the .vectors section of the ELF (arm-none-eabi-objcopy) and the symbol table
(arm-none-eabi-nm) and requires: the table at the start of flash (0x08000000, the boot
address), 16 + 102 entries, entry 0 = _stack_top, entry 1 = reset_handler, the fault entries
their handlers, each used IRQ its handler (Thumb bit set on every handler), and every other
entry the unexpected-interrupt handler (never 0: a stray interrupt must fault, not jump to 0).
Exits 1 listing every mismatch.
"""
import argparse
import struct
import subprocess
import sys
import tempfile

SYSTEM = 16
IRQS = 102
FLASH = 0x08000000


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--elf", required=True)
    ap.add_argument("--objcopy", default="arm-none-eabi-objcopy")
    ap.add_argument("--nm", default="arm-none-eabi-nm")
    ap.add_argument("--irq", action="append", default=[], help="NUMBER=HANDLER for each used interrupt")
    args = ap.parse_args()

    symbols = {}
    for line in subprocess.run([args.nm, args.elf], check=True, capture_output=True, text=True).stdout.splitlines():
        parts = line.split()
        if len(parts) == 3:
            symbols[parts[2]] = int(parts[0], 16)
    with tempfile.NamedTemporaryFile() as out:
        subprocess.run([args.objcopy, "-O", "binary", "-j", ".vectors", args.elf, out.name], check=True)
        data = open(out.name, "rb").read()
    headers = subprocess.run([args.objcopy.replace("objcopy", "objdump"), "-h", args.elf], check=True,
                             capture_output=True, text=True).stdout
    vectors_addr = None
    for line in headers.splitlines():
        parts = line.split()
        if len(parts) >= 4 and parts[1] == ".vectors":
            vectors_addr = int(parts[3], 16)

    errors = []
    if vectors_addr != FLASH:
        errors.append(f".vectors at {vectors_addr and hex(vectors_addr)}, not at the boot address {FLASH:#x}")
    if len(data) != 4 * (SYSTEM + IRQS):
        errors.append(f"{len(data) // 4} entries, expected {SYSTEM + IRQS}")
    words = struct.unpack(f"<{len(data) // 4}I", data)

    def handler(name):
        if name not in symbols:
            errors.append(f"no symbol {name}")
            return None
        return symbols[name] | 1

    expected = {0: symbols.get("_stack_top"), 1: handler("reset_handler"), 2: handler("nmi_handler"),
                3: handler("hard_fault_handler"), 4: handler("mem_manage_handler"), 5: handler("bus_fault_handler"),
                6: handler("usage_fault_handler")}
    for reserved in (7, 8, 9, 10, 13):
        expected[reserved] = 0
    unexpected = handler("unexpected_interrupt")
    for i in (11, 12, 14, 15):
        expected[i] = unexpected
    used = {}
    for spec in args.irq:
        number, name = spec.split("=")
        used[int(number)] = name
        expected[SYSTEM + int(number)] = handler(name)
    for irq in range(IRQS):
        expected.setdefault(SYSTEM + irq, unexpected)

    for index, want in sorted(expected.items()):
        if index >= len(words):
            break
        if words[index] != want:
            what = f"IRQ {index - SYSTEM}" if index >= SYSTEM else f"entry {index}"
            errors.append(f"{what}: {words[index]:#010x}, expected {want:#010x}" if want is not None else f"{what}: unknown")
    for index in range(1, min(len(words), SYSTEM + IRQS)):
        if expected.get(index, 1) != 0 and words[index] & 1 == 0:
            errors.append(f"entry {index}: {words[index]:#010x} without the Thumb bit")

    print(f"vector table at {FLASH:#x}: {len(words)} entries; stack top {words[0]:#010x};"
          f" {len(used)} interrupts with handlers: " + ", ".join(f"IRQ {n} {h}" for n, h in sorted(used.items())))
    for e in errors:
        print("error: " + e)
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
