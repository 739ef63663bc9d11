#!/usr/bin/python3
"""Plots a plcrt trace (CSV with header t,<block>.<port>...) to PNG, SVG or PDF figures.

Used by `plcrt sim --plot out.png`; also usable alone:
    /usr/bin/python3 tools/plot_trace.py trace.csv -o out.png [--signals a.y,b.y] [--title T]

Units and panels come from the sidecar `plcrt sim` writes next to the trace
(`<trace>.meta.json`: the unit of every column and the panels of the diagram's `plots:`
section); a trace without one is plotted without units, a panel per block. The panels of `plots:` come first (a
reference drawn over its measurement, in the panel's display unit); every other signal is drawn
in a panel of its unit, so that a position in m never shares an axis with a pressure in Pa.
Every traced signal is drawn: a panel holds at most MAX_LINES signals, a figure at most
MAX_PANELS panels, and further figures go to out-2.png, out-3.png, ... (one PDF holds them
all as pages). Needs matplotlib (Debian: python3-matplotlib).
"""
import argparse
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.backends.backend_pdf import PdfPages  # noqa: E402

MAX_LINES = 8    # lines per panel: beyond this a legend stops being readable
MAX_PANELS = 6   # panels per figure: beyond this a panel is too flat to read
# SI units shown in the unit people read them in (a `plots:` panel chooses its own).
DISPLAY = {"Pa": ("bar", 1e-5)}


def read_trace(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if len(rows) < 2:
        raise ValueError("the trace has no data rows")
    header = rows[0]
    if not header or header[0] != "t":
        raise ValueError("the first column of the header must be 't'")
    data = []
    for i, r in enumerate(rows[1:], start=2):
        if len(r) != len(header):
            raise ValueError(f"row {i} has {len(r)} values, the header {len(header)}")
        data.append([float(x) for x in r])
    cols = {h: [row[j] for row in data] for j, h in enumerate(header)}
    return header, cols


def read_meta(trace_path):
    path = trace_path + ".meta.json"
    if not os.path.exists(path):
        return {"units": {}, "panels": []}
    with open(path) as f:
        meta = json.load(f)
    return {"units": meta.get("units", {}), "panels": meta.get("panels", [])}


def layout(names, units, panels):
    """Panels as (title, unit, scale, [column]) in drawing order; every name appears once or more."""
    out = []
    shown = set()
    for p in panels:
        cols = [c for c in p["columns"] if c in names]
        if not cols:
            continue
        for k in range(0, len(cols), MAX_LINES):
            out.append((p["name"], p.get("unit", ""), p.get("scale", 1.0), cols[k:k + MAX_LINES]))
        shown.update(cols)
    groups = {}
    for n in names:
        if n in shown:
            continue
        if units:
            u = units.get(n, "")
            key = ("" if u == "1" else u, "")
        else:
            # A trace without its sidecar: no units are known, so signals of one block share
            # a panel (they are the likeliest to share a unit).
            key = ("", n.split(".")[0])
        groups.setdefault(key, []).append(n)
    for (u, block), cols in groups.items():
        shown_unit, scale = DISPLAY.get(u, (u, 1.0))
        for k in range(0, len(cols), MAX_LINES):
            out.append((block or shown_unit or "no unit", shown_unit, scale, cols[k:k + MAX_LINES]))
    return out


def page_name(output, k):
    root, ext = os.path.splitext(output)
    return output if k == 0 else f"{root}-{k + 1}{ext}"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("trace")
    ap.add_argument("-o", "--output", required=True)
    ap.add_argument("--signals", default="", help="comma-separated columns (or vector signals) to draw")
    ap.add_argument("--title", default="")
    ap.add_argument("--quiet", action="store_true", help="no message about the figures written")
    a = ap.parse_args()
    try:
        header, cols = read_trace(a.trace)
        meta = read_meta(a.trace)
    except (OSError, ValueError, json.JSONDecodeError) as e:
        print(f"plot_trace: {a.trace}: {e}", file=sys.stderr)
        return 2
    wanted = [s for s in a.signals.split(",") if s]
    names = [h for h in header[1:] if not wanted or h in wanted or h.split("[")[0] in wanted]
    if not names:
        print("plot_trace: no signal to draw", file=sys.stderr)
        return 2
    panels = layout(names, meta["units"], meta["panels"])
    t = cols["t"]
    pages = [panels[k:k + MAX_PANELS] for k in range(0, len(panels), MAX_PANELS)]
    pdf = PdfPages(a.output) if a.output.lower().endswith(".pdf") else None
    written = []
    for k, page in enumerate(pages):
        fig, axes = plt.subplots(len(page), 1, sharex=True, figsize=(9, 2.2 * len(page) + 0.8), squeeze=False)
        for ax, (title, unit, scale, members) in zip(axes[:, 0], page):
            for n in members:
                ax.plot(t, [scale * v for v in cols[n]], label=n, linewidth=1)
            ax.set_title(title, fontsize=9, loc="left")
            ax.set_ylabel(f"[{unit}]" if unit else "")
            ax.grid(True, alpha=0.3)
            ax.legend(loc="best", fontsize=7)
        axes[-1, 0].set_xlabel("t [s]")
        title = a.title + (f" ({k + 1}/{len(pages)})" if len(pages) > 1 else "")
        if title:
            fig.suptitle(title)
        fig.tight_layout()
        if pdf:
            pdf.savefig(fig)
        else:
            fig.savefig(page_name(a.output, k), dpi=110)
            written.append(page_name(a.output, k))
        plt.close(fig)
    if pdf:
        pdf.close()
        written = [a.output]
    if not a.quiet:
        lines = sum(len(p[3]) for p in panels)
        where = f"{len(pages)} pages of {a.output}" if pdf else ", ".join(written)
        print(f"plot_trace: {lines} lines in {len(panels)} panels: {where}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
