#!/usr/bin/env python3
"""Worst-case stack of each interrupt path of a Cortex-M firmware image.

Inputs: the image (ELF), its disassembly (arm-none-eabi-objdump -d), and the GCC call-graph
files (-fcallgraph-info=su, *.ci) of every object compiled from the project's sources.

For every function the stack frame comes from its .ci node ("N bytes (static)"; a function
with a dynamic or bounded-dynamic frame is an error). Functions without a .ci node (newlib's
memcpy/memset, libgcc helpers) get their frame from their own prologue in the disassembly
(push, vpush, sub sp). Calls come from both sources: the .ci edges and every bl/b.w to
another function's start in the disassembly (so compiler-generated helper calls that the
.ci does not list are not missed). An indirect call (.ci __indirect_call, or blx rN) must be
resolved by an --indirect rule naming the possible targets; an unresolved one on a checked
path is an error, and so is recursion.

Each --entry NAME=BOUND[@PRIORITY] is a path (PRIORITY 'sub': a function inside another path,
bounded and reported but not counted again in the total): its worst case (frames along the deepest call
chain) must not exceed BOUND bytes. The total, the thread-mode entry plus one exception per
distinct priority level (higher levels preempt lower ones; each adds its path and the
hardware's exception frame, --frame-bytes), must fit the main stack (--stack-bytes, or the
image's _stack_top - _stack_bottom). Exits 1 with the reasons when any bound is exceeded.
"""
import argparse
import re
import subprocess
import sys
from pathlib import Path

NODE_RE = re.compile(r'node: \{ title: "([^"]+)" label: "([^"]*)"')
EDGE_RE = re.compile(r'edge: \{ sourcename: "([^"]+)" targetname: "([^"]+)"')
STACK_RE = re.compile(r'\\n(\d+) bytes \((static|dynamic|dynamic,bounded)\)')
FUNC_RE = re.compile(r'^([0-9a-f]+) <([^>]+)>:$')
INSN_RE = re.compile(r'^\s*([0-9a-f]+):\s+(?:[0-9a-f]{4}\s?){1,2}\s+(\S+)\s*(.*)$')


def parse_ci(files):
    frames, kinds, names, edges = {}, {}, {}, {}
    for path in files:
        for line in Path(path).read_text(errors="replace").splitlines():
            m = NODE_RE.search(line)
            if m:
                title, label = m.group(1), m.group(2)
                names.setdefault(title, label.split("\\n")[0])
                s = STACK_RE.search(label)
                if s:
                    frames[title] = max(frames.get(title, 0), int(s.group(1)))
                    kinds[title] = s.group(2)
                continue
            m = EDGE_RE.search(line)
            if m:
                edges.setdefault(m.group(1), set()).add(m.group(2))
    return frames, kinds, names, edges


def prologue_bytes(lines):
    """Stack a function's own prologue reserves (for code without a .ci node)."""
    total = 0
    for mnemonic, operands in lines[:12]:
        if mnemonic.startswith("push") or (mnemonic.startswith("stmdb") and operands.startswith("sp!")):
            regs = operands[operands.index("{") + 1:operands.index("}")]
            count = 0
            for part in regs.split(","):
                part = part.strip()
                if "-" in part:
                    a, b = part.split("-")
                    count += int(b.strip()[1:]) - int(a.strip()[1:]) + 1
                elif part:
                    count += 1
            total += 4 * count
        elif mnemonic.startswith("vpush"):
            regs = operands[operands.index("{") + 1:operands.index("}")]
            size = 8 if regs.strip().startswith("d") else 4
            count = 0
            for part in regs.split(","):
                part = part.strip()
                if "-" in part:
                    a, b = part.split("-")
                    count += int(b.strip()[1:]) - int(a.strip()[1:]) + 1
                elif part:
                    count += 1
            total += size * count
        elif mnemonic.startswith("sub") and operands.startswith("sp, sp, #") or \
                (mnemonic.startswith("sub") and operands.startswith("sp, #")):
            total += int(operands.split("#")[1].split()[0], 0)
    return total


def parse_disassembly(text):
    functions = {}   # name -> list of (mnemonic, operands)
    calls = {}       # name -> set of callee names
    indirect = {}    # name -> count of blx rN
    current = None
    for line in text.splitlines():
        m = FUNC_RE.match(line)
        if m:
            current = m.group(2)
            functions[current] = []
            calls.setdefault(current, set())
            continue
        if current is None:
            continue
        m = INSN_RE.match(line)
        if not m:
            continue
        mnemonic, operands = m.group(2), m.group(3)
        functions[current].append((mnemonic, operands))
        target = re.search(r"<([^>+]+)>", operands)
        base = mnemonic.split(".")[0]
        if base in ("bl", "b") and target and "+" not in operands.split("<")[1] and target.group(1) != current:
            calls[current].add(target.group(1))
        elif base == "blx" and re.match(r"r\d+|ip|lr", operands.strip()):
            indirect[current] = indirect.get(current, 0) + 1
    return functions, calls, indirect


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--elf", required=True)
    ap.add_argument("--objdump", default="arm-none-eabi-objdump")
    ap.add_argument("--nm", default="arm-none-eabi-nm")
    ap.add_argument("--ci-dir", action="append", default=[], help="searched recursively for *.ci")
    ap.add_argument("--entry", action="append", default=[], help="NAME=BOUND[@PRIORITY]; priority 'thread' for main")
    ap.add_argument("--indirect", action="append", default=[],
                    help="CALLER_REGEX=TARGET_REGEX: the indirect calls of matching callers may reach these")
    ap.add_argument("--frame-bytes", type=int, default=108,
                    help="exception entry: 26 words with the FPU context, + 4 alignment")
    ap.add_argument("--stack-bytes", type=int, default=0)
    ap.add_argument("--report", help="also write the report here")
    ap.add_argument("--expect-failure", metavar="TEXT",
                    help="invert: succeed only if the check fails with TEXT in its report "
                         "(shows the check detects what it claims to)")
    args = ap.parse_args()

    ci_files = sorted({p for d in args.ci_dir for p in Path(d).rglob("*.ci")})
    if not ci_files:
        print(f"error: no .ci call-graph files under {args.ci_dir}", file=sys.stderr)
        return 1
    frames, kinds, names, ci_edges = parse_ci(ci_files)
    dis = subprocess.run([args.objdump, "-d", "--no-show-raw-insn", args.elf], check=True,
                         capture_output=True, text=True).stdout
    # --no-show-raw-insn drops the encodings; the instruction pattern then has no hex words.
    global INSN_RE
    INSN_RE = re.compile(r"^\s*([0-9a-f]+):\s+(\S+)\s*(.*)$")
    functions, dis_calls, dis_indirect = parse_disassembly(dis)

    stack_bytes = args.stack_bytes
    if stack_bytes == 0:
        syms = subprocess.run([args.nm, args.elf], check=True, capture_output=True, text=True).stdout
        addr = {l.split()[2]: int(l.split()[0], 16) for l in syms.splitlines() if len(l.split()) == 3}
        stack_bytes = addr["_stack_top"] - addr["_stack_bottom"]

    rules = []
    for rule in args.indirect:
        caller, targets = rule.split("=", 1)
        rules.append((re.compile(caller), re.compile(targets)))
    all_names = set(functions) | set(frames)

    def display(f):
        return names.get(f, f)

    def resolve_indirect(f):
        out = set()
        matched = False
        for caller, targets in rules:
            if caller.search(display(f)) or caller.search(f):
                matched = True
                out |= {g for g in all_names if targets.search(display(g)) or targets.search(g)}
        return matched, out

    errors = []
    memo = {}

    def frame_of(f):
        if f in frames:
            if kinds.get(f) != "static":
                errors.append(f"{display(f)}: {kinds.get(f)} stack frame (alloca or VLA): no static bound")
            return frames[f]
        if f in functions:
            return prologue_bytes(functions[f])
        errors.append(f"{display(f)}: neither a .ci node nor code in the image")
        return 0

    def worst(f, chain):
        if f in chain:
            errors.append("recursion: " + " -> ".join(display(x) for x in chain + [f]))
            return 0, [f]
        if f in memo:
            return memo[f]
        callees = set(dis_calls.get(f, set()))
        for c in ci_edges.get(f, set()):
            if c == "__indirect_call":
                continue
            # A .ci edge to a function that was inlined everywhere has no code: its frame is
            # part of the caller's. Only edges to emitted functions are followed.
            if c in functions:
                callees.add(c)
        has_indirect = "__indirect_call" in ci_edges.get(f, set()) or dis_indirect.get(f, 0) > 0
        if has_indirect:
            matched, targets = resolve_indirect(f)
            if not matched:
                errors.append(f"{display(f)}: indirect call with no --indirect rule")
            callees |= targets
        best, best_chain = 0, []
        for c in sorted(callees):
            depth, sub = worst(c, chain + [f])
            if depth > best or not best_chain:
                best, best_chain = depth, sub
        result = (frame_of(f) + best, [f] + best_chain)
        memo[f] = result
        return result

    lines = []
    levels = {}
    failed = False
    for spec in args.entry:
        name, rest = spec.split("=", 1)
        bound, _, priority = rest.partition("@")
        if name not in functions:
            errors.append(f"entry {name}: not in the image")
            continue
        depth, chain = worst(name, [])
        ok = depth <= int(bound)
        failed |= not ok
        shown = display(name).split("(")[0].replace("ltp::", "") if name.startswith("_Z") else name
        lines.append(f"{shown:28s} {depth:6d} B  (bound {int(bound):5d} B, priority {priority or 'thread'})"
                     f"  {'ok' if ok else 'EXCEEDS BOUND'}")
        lines.append("    deepest chain: " + " -> ".join(f"{display(c)} [{frame_of(c)}]" for c in chain))
        key = priority or "thread"
        if key != "sub":  # a part of another path, reported and bounded on its own
            levels[key] = max(levels.get(key, 0), depth)

    total = levels.get("thread", 0)
    for key, depth in levels.items():
        if key != "thread":
            total += depth + args.frame_bytes
    ok_total = total <= stack_bytes
    failed |= not ok_total
    lines.append(f"all levels nested (thread + {len(levels) - ('thread' in levels)} exception levels,"
                 f" {args.frame_bytes} B exception frame each): {total} B of the {stack_bytes} B main stack"
                 f"  {'ok' if ok_total else 'EXCEEDS THE STACK'}")
    for e in sorted(set(errors)):
        lines.append("error: " + e)
    report = "\n".join(lines) + "\n"
    print(report, end="")
    if args.report:
        Path(args.report).parent.mkdir(parents=True, exist_ok=True)
        Path(args.report).write_text(report)
    bad = failed or bool(errors)
    if args.expect_failure is not None:
        detected = bad and args.expect_failure in report
        print(f"expected failure '{args.expect_failure}': {'detected' if detected else 'NOT detected'}")
        return 0 if detected else 1
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
