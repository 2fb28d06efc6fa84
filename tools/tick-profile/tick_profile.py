#!/usr/bin/python3
"""Where the joint tick's instructions go, by source line (issue 16's cut starts here).

Reads a QEMU log made with `-d exec,nochain,in_asm` of the joint benchmark
(fwbench_joint_bench.elf), counts the instructions executed in each translation block of
JointModule::tick (everything the tick calls is inlined into it at -O2), and maps every
instruction to its source file and line with addr2line on the same code built with -g
(tick-profile.sh checks that the .text is identical). The benchmark runs its six full-tick
cases one after another with the same number of calls; --case picks one (0: Kalman, joint
still, the figure docs/performance.md reports).

  tick_profile.py TRACE ELF [--case N] [--cases 6] [--lines 40]
"""
import argparse
import collections
import re
import subprocess
import sys


def tick_range(elf):
    out = subprocess.run(["arm-none-eabi-nm", "-C", "-S", elf], capture_output=True, text=True, check=True).stdout
    for line in out.splitlines():
        parts = line.split(maxsplit=3)
        if len(parts) == 4 and parts[3].startswith("ltp::joint::JointModule::tick("):
            start, size = int(parts[0], 16), int(parts[1], 16)
            return start, start + size
    sys.exit("tick_profile: JointModule::tick not found in " + elf)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("trace")
    ap.add_argument("elf")
    ap.add_argument("--case", type=int, default=0)
    ap.add_argument("--cases", type=int, default=6)
    ap.add_argument("--lines", type=int, default=40)
    a = ap.parse_args()
    lo, hi = tick_range(a.elf)

    blocks = {}  # translation block start -> its instruction addresses
    current = None
    chunk = 1000  # tick entries per counter: the case's share is cut on chunk boundaries
    counters = [collections.Counter()]
    entries = 0
    with open(a.trace, errors="replace") as f:
        for line in f:
            if line.startswith("IN:"):
                current = None
                continue
            m = re.match(r"^0x([0-9a-f]{8}):", line)
            if m:
                addr = int(m.group(1), 16)
                if current is None:
                    current = addr if addr not in blocks else -1
                    if current != -1:
                        blocks[addr] = []
                if current != -1:
                    blocks[current].append(addr)
                continue
            if line.startswith("Trace"):
                current = None
                m = re.search(r"\[[0-9a-f]+/([0-9a-f]+)/", line)
                if not m:
                    continue
                addr = int(m.group(1), 16)
                if lo <= addr < hi:
                    if addr == lo:
                        entries += 1
                        if entries % chunk == 0:
                            counters.append(collections.Counter())
                    counters[-1][addr] += 1
    per_case = len(counters) // a.cases
    if per_case == 0:
        sys.exit("tick_profile: too few ticks in the trace (%d)" % entries)
    selected = collections.Counter()
    for c in counters[a.case * per_case:(a.case + 1) * per_case]:
        selected.update(c)
    ticks = selected[lo]
    per_instruction = collections.Counter()
    for start, n in selected.items():
        for addr in blocks.get(start, []):
            per_instruction[addr] += n
    addrs = sorted(per_instruction)
    names = subprocess.run(["arm-none-eabi-addr2line", "-e", a.elf] + ["%x" % x for x in addrs],
                           capture_output=True, text=True, check=True).stdout.splitlines()
    by_line, by_file = collections.Counter(), collections.Counter()
    for addr, name in zip(addrs, names):
        where = re.sub(r" \(discriminator \d+\)", "", name)
        where = re.sub(r"^.*?/(firmware|board|tests)/", r"\1/", where)
        where = re.sub(r"^.*/include/(arm_acle\.h)", r"gcc:\1", where)
        by_line[where] += per_instruction[addr] / ticks
        by_file[where.rsplit(":", 1)[0]] += per_instruction[addr] / ticks
    print("case %d: %d ticks, %.1f instructions per tick (QEMU translation blocks of JointModule::tick)" %
          (a.case, ticks, sum(per_instruction.values()) / ticks))
    print("\nper file")
    for where, n in by_file.most_common():
        print("%8.1f  %s" % (n, where))
    print("\nper line (top %d)" % a.lines)
    for where, n in by_line.most_common(a.lines):
        print("%8.1f  %s" % (n, where))


if __name__ == "__main__":
    main()
