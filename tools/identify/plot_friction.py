#!/usr/bin/env python3
"""Seed 000 Fig. 2 from `ltp identify friction`'s report: friction against velocity.

Reads REPORT/points.csv (one point per constant-velocity move: mean and spread) and
REPORT/curves.csv (the Stribeck fit, the config's model and the fit +- one sigma of the
uncertainty level that applies at each velocity) and writes REPORT/friction.png.
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def rows(path):
    with open(path, newline="") as f:
        return [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]


def main() -> int:
    if len(sys.argv) != 3:
        print("usage: plot_friction.py REPORT_DIR TITLE", file=sys.stderr)
        return 2
    d, title = sys.argv[1], sys.argv[2]
    pts = rows(f"{d}/points.csv")
    cur = rows(f"{d}/curves.csv")
    fig, ax = plt.subplots(figsize=(8, 4.5))
    # Each direction its own curve (the friction jumps at zero velocity).
    for side, label in ((-1, True), (1, False)):
        c = sorted((r for r in cur if r["velocity_rad_s"] * side > 0), key=lambda r: r["velocity_rad_s"])
        v = [r["velocity_rad_s"] for r in c]
        if c and c[0]["fit_nm"] == c[0]["fit_nm"]:  # not NaN: a fit exists
            ax.fill_between(v, [r["fit_minus_sigma_nm"] for r in c], [r["fit_plus_sigma_nm"] for r in c],
                            color="tab:blue", alpha=0.2,
                            label="fit +- sigma (the two uncertainty levels)" if label else None)
            ax.plot(v, [r["fit_nm"] for r in c], color="tab:blue", label="Stribeck fit" if label else None)
        ax.plot(v, [r["model_nm"] for r in c], color="tab:gray", linestyle="--",
                label="config's model" if label else None)
    ax.errorbar([p["measured_velocity_rad_s"] for p in pts], [p["friction_nm"] for p in pts],
                yerr=[p["spread_nm"] for p in pts], fmt="o", color="black", markersize=4,
                capsize=2, label="measured (mean, spread)")
    ax.set_xscale("symlog", linthresh=min([abs(p["velocity_rad_s"]) for p in pts] or [0.01]))
    ax.set_xlabel("velocity [rad/s]")
    ax.set_ylabel("friction torque [Nm]")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    ax.set_title(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(f"{d}/friction.png", dpi=90)
    return 0


if __name__ == "__main__":
    sys.exit(main())
