"""Figures of the demo pipeline from its final document (a grantraj chain's output).

usage: /usr/bin/python3 datasets/plot_demo.py OUT.h5 FIGURE_DIR
Writes msd.png (the MSD tensor's diagonal and |xz| against lag strain, the paper's
Fig. 3 axes), vpdf.png (velocity-fluctuation PDFs on a log scale, Fig. 2a) and, when
the document has a spectrum, spectrum.png (E(k)/E(2 pi/L), Fig. 5; open symbols are
beyond the trusted k <= pi/d).
"""
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

doc, outdir = sys.argv[1], sys.argv[2]
with h5py.File(doc, "r") as f:
    m = f["analysis/msd"]
    s, v = m["lag_strain"][1:], m["value"][1:]
    unit = m["value"].attrs["unit"]
    fig, ax = plt.subplots(figsize=(5, 4))
    for (i, j), name in [((0, 0), "xx"), ((2, 2), "zz"), ((1, 1), "yy"), ((0, 2), "|xz|")]:
        ax.loglog(s, np.abs(v[:, i, j]), label=name)
    ref = s[(s > 0.05) & (s < 0.5)]
    y0 = v[np.searchsorted(s, ref[0]), 1, 1]
    ax.loglog(ref, y0 * (ref / ref[0]) ** 1.8, "k--", lw=0.8, label="slope 1.8")
    ref = s[s > 1]
    y1 = v[np.searchsorted(s, ref[0]), 1, 1]
    ax.loglog(ref, y1 * (ref / ref[0]), "k:", lw=0.8, label="slope 1")
    ax.set_xlabel("lag strain  $\\dot\\gamma \\Delta t$")
    ax.set_ylabel(f"$\\langle \\Delta u_i \\Delta u_j \\rangle$ [{unit}]")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(f"{outdir}/msd.png", dpi=120)

    p = f["analysis/velocity/pdf"]
    x, dens = p["bin_center"][()], p["density"][()]
    fig, ax = plt.subplots(figsize=(5, 4))
    for d, name in enumerate("xyz"):
        ok = dens[:, d] > 0
        ax.semilogy(x[ok], dens[ok, d], ".-", ms=3, label=f"$\\delta v_{name}$")
    g = np.exp(-x**2 / 2) / np.sqrt(2 * np.pi)
    ax.semilogy(x, g, "k--", lw=0.8, label="Gaussian")
    ax.set_xlabel("$\\delta v / \\sigma$")
    ax.set_ylabel("PDF")
    ax.set_ylim(1e-6, 1)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(f"{outdir}/vpdf.png", dpi=120)
    figures = [f"{outdir}/msd.png", f"{outdir}/vpdf.png"]
    if "analysis/spectrum" in f:
        sp = f["analysis/spectrum"]
        k, e, de = sp["k"][()], sp["E_normalised"][()], sp["E_normalised_error"][()]
        ok = sp["trusted"][()].astype(bool)
        fig, ax = plt.subplots(figsize=(5, 4))
        ax.errorbar(k[ok], e[ok], de[ok], fmt="o-", ms=4, label="k <= pi/d")
        ax.plot(k[~ok], e[~ok], "o", mfc="none", ms=4, color="C0", label="beyond pi/d")
        ax.axhline(0, color="k", lw=0.5)
        ax.set_xscale("log")
        ax.set_xlabel(f"k [{sp['k'].attrs['unit']}]")
        ax.set_ylabel("E(k) / E(2 pi/L)")
        ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(f"{outdir}/spectrum.png", dpi=120)
        figures.append(f"{outdir}/spectrum.png")
print("figures:", " ".join(figures))
