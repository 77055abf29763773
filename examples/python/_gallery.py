"""Shared plumbing of the gallery scripts: paths, the Agg backend, saving small PNGs."""
import argparse
import os
import sys

import matplotlib

matplotlib.use("Agg")  # no display needed: the scripts only write PNGs
import matplotlib.pyplot as plt  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.abspath(os.path.join(HERE, "..", ".."))
sys.path.insert(0, os.path.join(REPO, "bindings", "python"))  # when PYTHONPATH is not set

import shellfrag  # noqa: E402,F401

FIGURES = os.path.join(REPO, "docs", "figures")


def parser(description):
    p = argparse.ArgumentParser(description=description)
    p.add_argument("--out", default=FIGURES, help="directory for the PNG (default docs/figures)")
    p.add_argument("--paper", action="store_true", help="paper-size run (hours, not minutes)")
    return p


def save(fig, out_dir, name):
    os.makedirs(out_dir, exist_ok=True)
    path = os.path.join(out_dir, name)
    fig.savefig(path, dpi=90)
    plt.close(fig)
    print("wrote %s (%d kB)" % (path, os.path.getsize(path) // 1024))
    return path


def positive(xs, ys):
    """Pairs with finite, positive y (empty bins and NaN means are not drawn)."""
    pts = [(x, y) for x, y in zip(list(xs), list(ys)) if y == y and y > 0]
    return [p[0] for p in pts], [p[1] for p in pts]
