#!/usr/bin/python3
"""Plots a plcrt trace (CSV with header t,<block>.<port>...) to a PNG.

Used by `plcrt sim --plot out.png`; also usable alone:
    /usr/bin/python3 tools/plot_trace.py trace.csv -o out.png [--signals a.y,b.y] [--title T]
Signals whose names share a block are drawn in one panel, at most 8 panels.
Needs matplotlib (Debian: python3-matplotlib).
"""
import argparse
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("trace")
    ap.add_argument("-o", "--output", required=True)
    ap.add_argument("--signals", default="")
    ap.add_argument("--title", default="")
    a = ap.parse_args()
    with open(a.trace, newline="") as f:
        rows = list(csv.reader(f))
    if len(rows) < 2:
        print("plot_trace: the trace has no data rows", file=sys.stderr)
        return 2
    header = rows[0]
    cols = list(zip(*[[float(x) for x in r] for r in rows[1:]]))
    t = cols[0]
    wanted = [s for s in a.signals.split(",") if s]
    names = [h for h in header[1:] if not wanted or h in wanted or h.split("[")[0] in wanted]
    groups = {}
    for n in names:
        groups.setdefault(n.split(".")[0], []).append(n)
    keys = list(groups)[:8]
    fig, axes = plt.subplots(len(keys), 1, sharex=True, figsize=(9, 2.2 * len(keys) + 0.6), squeeze=False)
    for ax, k in zip(axes[:, 0], keys):
        for n in groups[k]:
            ax.plot(t, cols[header.index(n)], label=n, linewidth=1)
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize=7)
    axes[-1, 0].set_xlabel("t [s]")
    if a.title:
        fig.suptitle(a.title)
    fig.tight_layout()
    fig.savefig(a.output, dpi=110)
    return 0


if __name__ == "__main__":
    sys.exit(main())
