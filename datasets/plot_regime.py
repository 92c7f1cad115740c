"""The shear-rate sweep's figure: each quantity against the shear rate, a line per phi.

usage: /usr/bin/python3 plot_regime.py rates.tsv OUT.png   (writes OUT.png and OUT.pdf)
"""
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

PANELS = [  # (column, label, log y)
    ("D_xx/gd2", r"$D_{xx}/\dot\gamma d^2$", False),
    ("D_zz/gd2", r"$D_{zz}/\dot\gamma d^2$", False),
    ("D_yy/gd2", r"$D_{yy}/\dot\gamma d^2$", False),
    ("T/(gd)2", r"$T/(\dot\gamma d)^2$", False),
    ("G2_y", r"excess kurtosis $G_2$ of $\delta v_y$", True),
    ("p/rhod2g2", r"$p/(\rho d^2 \dot\gamma^2)$", True),
    ("coordination", r"coordination $Z$", False),
    ("I", r"inertial number $I$", True),
]


def read(path):
    with open(path) as f:
        head = f.readline().rstrip("\n").split("\t")
        rows = [dict(zip(head, line.rstrip("\n").split("\t"))) for line in f if line.strip()]
    return rows


def num(r, k):
    v = r.get(k, "")
    return float(v) if v not in ("", None) else math.nan


def main(tsv, out):
    rows = read(tsv)
    phis = sorted({num(r, "phi") for r in rows})
    fig, axes = plt.subplots(2, 4, figsize=(14, 6.5), constrained_layout=True)
    for ax, (col, label, logy) in zip(axes.flat, PANELS):
        for phi in phis:
            sel = sorted((r for r in rows if num(r, "phi") == phi), key=lambda r: num(r, "shear_rate"))
            x = np.array([num(r, "shear_rate") for r in sel])
            y = np.array([num(r, col) for r in sel])
            e = np.array([num(r, col + "_err") for r in sel])
            ok = np.isfinite(y)
            ax.errorbar(x[ok], y[ok], yerr=np.where(np.isfinite(e[ok]), e[ok], 0), marker="o", ms=4, capsize=2,
                        label=f"φ = {phi:.3g}")
        ax.set_xscale("log")
        if logy:
            ax.set_yscale("log")
        ax.set_xlabel(r"shear rate $\dot\gamma$ [$\sqrt{k_n/m}$]")
        ax.set_ylabel(label)
        ax.axvline(1e-3, color="0.8", lw=0.8, zorder=0)
    axes.flat[0].legend(fontsize=8)
    fig.suptitle("Shear-rate sweep (e_n = 0.7, L = 10; grey line: the paper's rate; datasets/regime.mk)", fontsize=10)
    fig.savefig(out, dpi=110)
    fig.savefig(out.rsplit(".", 1)[0] + ".pdf")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
