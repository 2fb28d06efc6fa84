#!/usr/bin/python3
"""docs/equations.md against the code's equation tags (issue 16).

Every function that implements a numbered equation or named method of a seed carries one
comment of the form

    // Implements seed 000 eq. (5) (docs/equations.md).
    // Implements seed 000 eq. (1), eq. (8)-(11) (docs/equations.md).   (the seed carries over)

This check fails when a row of docs/equations.md has no tag in the code, when a tag names an
equation with no row, or when a row's "where" column does not name a file that holds its tag.
With --index it prints every tag's file:line (what the rows' line numbers should read).

  equation_tags.py SOURCE_DIR [--index]
"""
import os
import re
import sys

CODE_DIRS = ("firmware", "board", "host", "sim")
TAG = re.compile(r"//\s*Implements (.*?) \(docs/equations\.md\)\.")


def split_tag(text):
    """'seed 000 eq. (1), eq. (8)-(11)' -> [('000', 'eq. (1)'), ('000', 'eq. (8)-(11)')]"""
    out, seed = [], None
    for item in (s.strip() for s in text.split(",")):
        m = re.match(r"seed (00[01]) (.+)$", item)
        if m:
            seed, item = m.group(1), m.group(2)
        if seed is None:
            raise ValueError("a tag must start with its seed: '%s'" % text)
        out.append((seed, item))
    return out


def code_tags(root):
    tags = {}
    for d in CODE_DIRS:
        for base, _, files in os.walk(os.path.join(root, d)):
            for name in files:
                if not name.endswith((".cpp", ".hpp", ".h", ".c")):
                    continue
                path = os.path.join(base, name)
                with open(path, errors="replace") as f:
                    for number, line in enumerate(f, 1):
                        m = TAG.search(line)
                        if m:
                            for key in split_tag(m.group(1)):
                                tags.setdefault(key, []).append((os.path.relpath(path, root), number))
    return tags


def doc_rows(root):
    rows, seed = {}, None
    with open(os.path.join(root, "docs/equations.md")) as f:
        for line in f:
            m = re.match(r"## Seed (00[01])", line)
            if m:
                seed = m.group(1)
                continue
            if seed is None or not line.startswith("| ") or line.startswith("| eq.") or line.startswith("| ---"):
                continue
            cells = [c.strip() for c in line.strip().strip("|").split("|")]
            first = cells[0].split(",")[0].strip()
            if first in ("—", "-"):
                continue  # not in the seed
            key = "eq. " + first if first.startswith("(") else first
            rows[(seed, key)] = cells[2] if len(cells) > 2 else ""
    return rows


def main():
    root = sys.argv[1]
    tags, rows = code_tags(root), doc_rows(root)
    if "--index" in sys.argv:
        for (seed, key), where in sorted(tags.items()):
            print("seed %s %-14s %s" % (seed, key, ", ".join("%s:%d" % w for w in where)))
        return 0
    problems = []
    for key, where in sorted(rows.items()):
        if key not in tags:
            problems.append("docs/equations.md: seed %s %s has no '// Implements' tag in the code" % key)
            continue
        files = {os.path.basename(p) for p, _ in tags[key]}
        if not any(f in where for f in files):
            problems.append("docs/equations.md: seed %s %s names none of the files that hold its tag (%s)" %
                            (key[0], key[1], ", ".join(sorted(files))))
    for key, where in sorted(tags.items()):
        if key not in rows:
            problems.append("%s:%d: tag seed %s %s has no row in docs/equations.md" % (where[0][0], where[0][1], key[0], key[1]))
    for p in problems:
        print(p)
    print("%d rows, %d tagged equations, %d problems" % (len(rows), len(tags), len(problems)))
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
