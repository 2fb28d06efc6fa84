#!/usr/bin/env python3
"""Plot columns of an ltp-sim CSV into a PNG: one panel per --panel (comma-separated columns)."""
import argparse
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main() -> int:
    p = argparse.ArgumentParser()
    p.add_argument("csv")
    p.add_argument("png")
    p.add_argument("--x", default="t_s")
    p.add_argument("--title", default="")
    p.add_argument("--panel", action="append", required=True)
    a = p.parse_args()
    with open(a.csv, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        print(f"{a.csv}: no rows", file=sys.stderr)
        return 1
    x = [float(r[a.x]) for r in rows]
    fig, axes = plt.subplots(len(a.panel), 1, sharex=True, figsize=(9, 2.6 * len(a.panel)), squeeze=False)
    for ax, panel in zip(axes[:, 0], a.panel):
        for col in panel.split(","):
            if col not in rows[0]:
                print(f"{a.csv}: no column {col}", file=sys.stderr)
                return 1
            ax.plot(x, [float(r[col]) for r in rows], label=col, linewidth=1.0)
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize=8)
    axes[-1, 0].set_xlabel(a.x)
    fig.suptitle(a.title, fontsize=10)
    fig.tight_layout()
    fig.savefig(a.png, dpi=90)
    return 0


if __name__ == "__main__":
    sys.exit(main())
