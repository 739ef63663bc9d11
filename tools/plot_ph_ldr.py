#!/usr/bin/env python3
"""Figures of a PH-LDR run like seed 000's Figs 10-13 (star) and 15-18 (helix).

Reads a trace written by
  plcrt sim diagrams/seeds/ph_ldr_star.yaml --trace run.csv \
      --signals ref.p,robot.true_p,e3d.y,rho.y1,rho.y2,rho.y3,robot.true_q,cmd.y
and draws one PNG with four panels: the desired and the true platform path in 3-D, e_3D(t)
(eq 34), the axis errors rho_i - q_i, and the three valve voltages. Needs Debian's
python3-matplotlib (run with /usr/bin/python3).
"""
import argparse
import csv

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("trace")
    ap.add_argument("-o", "--output", required=True)
    ap.add_argument("--title", default="PH-LDR")
    ap.add_argument("--from", dest="t0", type=float, default=0.0, help="first time shown [s]")
    a = ap.parse_args()
    with open(a.trace) as f:
        rows = list(csv.reader(f))
    head, data = rows[0], rows[1:]
    col = {n: i for i, n in enumerate(head)}
    need = ["t", "ref.p[0]", "ref.p[1]", "ref.p[2]", "robot.true_p[0]", "robot.true_p[1]", "robot.true_p[2]",
            "e3d.y", "rho.y1", "rho.y2", "rho.y3", "robot.true_q[0]", "robot.true_q[1]", "robot.true_q[2]",
            "cmd.y[0]", "cmd.y[1]", "cmd.y[2]"]
    missing = [n for n in need if n not in col]
    if missing:
        raise SystemExit(f"{a.trace}: missing columns {', '.join(missing)} (see --help for the --signals to trace)")
    data = [r for r in data if float(r[col["t"]]) >= a.t0]

    def c(n, scale=1.0):
        return [float(r[col[n]]) * scale for r in data]

    t = c("t")
    fig = plt.figure(figsize=(12, 9))
    ax = fig.add_subplot(2, 2, 1, projection="3d")
    ax.plot(c("ref.p[0]", 100), c("ref.p[1]", 100), c("ref.p[2]", 100), "k--", lw=1, label="desired")
    ax.plot(c("robot.true_p[0]", 100), c("robot.true_p[1]", 100), c("robot.true_p[2]", 100), "r", lw=0.8,
            label="actual (ground truth)")
    ax.set_xlabel("x [cm]")
    ax.set_ylabel("y [cm]")
    ax.set_zlabel("z [cm]")
    ax.legend(loc="upper left", fontsize=8)
    ax.set_title("platform path")
    ax2 = fig.add_subplot(2, 2, 2)
    ax2.plot(t, c("e3d.y", 1000), "b", lw=0.8)
    ax2.set_ylabel("e_3D [mm] (eq 34)")
    ax2.set_xlabel("t [s]")
    ax2.grid(True, alpha=0.3)
    ax2.set_title("overall error")
    ax3 = fig.add_subplot(2, 2, 3)
    for i, colr in zip(range(3), "rgb"):
        e = [(float(r[col[f"rho.y{i + 1}"]]) - float(r[col[f"robot.true_q[{i}]"]])) * 1000 for r in data]
        ax3.plot(t, e, colr, lw=0.7, label=f"e{i + 1}")
    ax3.set_ylabel("rho_i - q_i [mm]")
    ax3.set_xlabel("t [s]")
    ax3.grid(True, alpha=0.3)
    ax3.legend(fontsize=8)
    ax3.set_title("axis tracking errors")
    ax4 = fig.add_subplot(2, 2, 4)
    for i, colr in zip(range(3), "rgb"):
        ax4.plot(t, c(f"cmd.y[{i}]"), colr, lw=0.7, label=f"axis {i + 1}")
    ax4.set_ylabel("valve command [V]")
    ax4.set_xlabel("t [s]")
    ax4.grid(True, alpha=0.3)
    ax4.legend(fontsize=8)
    ax4.set_title("MPYE voltages")
    fig.suptitle(a.title)
    fig.tight_layout()
    fig.savefig(a.output, dpi=90)


if __name__ == "__main__":
    main()
