#!/usr/bin/python3
"""Render a fuzzy control surface CSV (x,y,z rows on a grid, header with the three names) as a
3-D surface PNG, like seed 002 Fig. 14. Called by `plcrt fuzzy surface FILE -o out.png`.

usage: plot_surface.py surface.csv out.png [title]
"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def main(argv):
    if len(argv) < 3:
        print(__doc__, file=sys.stderr)
        return 2
    with open(argv[1]) as f:
        names = f.readline().strip().split(",")
    data = np.loadtxt(argv[1], delimiter=",", skiprows=1, ndmin=2)
    xs, ys = np.unique(data[:, 0]), np.unique(data[:, 1])
    if len(xs) * len(ys) != len(data):
        print("error: the CSV is not a full grid", file=sys.stderr)
        return 2
    z = data[:, 2].reshape(len(xs), len(ys))
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    fig = plt.figure(figsize=(7, 5))
    ax = fig.add_subplot(projection="3d")
    ax.plot_surface(X, Y, z, cmap="viridis", linewidth=0, antialiased=True)
    ax.set_xlabel(names[0])
    ax.set_ylabel(names[1])
    ax.set_zlabel(names[2])
    if len(argv) > 3:
        ax.set_title(argv[3])
    fig.tight_layout()
    fig.savefig(argv[2], dpi=100)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
