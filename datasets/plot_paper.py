"""The paper's five figures from the campaign (datasets/paper.mk), numbered as the compiled
paper numbers them, PNG and PDF.

usage: /usr/bin/python3 plot_paper.py RUNS OUT_DIR
Reads OUT_DIR/results.tsv (paper_table.py) and, for the curves, RUNS/SCENE/{v,msd,
spectrum,length}.h5. Colours are e_n, symbols the tensor or velocity component.
  fig1  (a) delta v_z PDFs at e_n = 0.7 for each phi, inset the tail slope against phi;
        (b) <delta v_i^2>/(gdot d)^2 and (c) the excess kurtosis against phi
  fig2  <Delta y^2> against strain at phi = 0.57, e_n = 0.7, with the fitted power laws
  fig3  D_xx, D_zz, D_yy, -D_xz over gdot d^2 against phi, inset the anisotropy
  fig4  the same over d sqrt(T), inset xi = D_yy/D_KT
  fig5  E(k)/E(2 pi/L) at e_n = 0.7 for each phi over the trusted shells (k <= pi/d),
        inset the grid-free integral length (integral-length --pairs) against phi
"""
import csv
import os
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

runs, out = sys.argv[1], sys.argv[2]
with open(os.path.join(out, "results.tsv")) as f:
    rows = list(csv.DictReader((line for line in f if not line.startswith("#")), delimiter="\t"))
ENS = sorted({r["e_n"] for r in rows})
COLOR = {e: c for e, c in zip(ENS, ["C3", "C0", "C2"])}
COMP = {"xx": "o", "zz": "s", "yy": "^", "xz": "D"}
VCOMP = {"x": "o", "y": "^", "z": "s"}
plt.rcParams.update({"font.size": 9, "legend.fontsize": 7})


def series(e, key):
    sel = sorted((r for r in rows if r["e_n"] == e), key=lambda r: float(r["phi"]))
    phi = np.array([float(r["phi"]) for r in sel])
    v = np.array([float(r[key]) for r in sel])
    err = np.array([float(r[key + "_err"]) for r in sel]) if key + "_err" in sel[0] else None
    return phi, v, err, [r["scene"] for r in sel]


def save(fig, name):
    fig.savefig(os.path.join(out, name + ".png"), dpi=150)
    fig.savefig(os.path.join(out, name + ".pdf"), metadata={"CreationDate": None})  # the same bytes every run
    plt.close(fig)


def inset(ax, where, key, ylabel):
    """An inset of KEY against phi, one line per e_n, with error bars."""
    ins = ax.inset_axes(where)
    for e in ENS:
        phi, v, err, _ = series(e, key)
        ins.errorbar(phi, v, err, fmt="o-", ms=2.5, lw=0.8, color=COLOR[e])
    ins.set_xlabel("φ", fontsize=6, labelpad=0)
    ins.set_ylabel(ylabel, fontsize=6, labelpad=0)
    ins.tick_params(labelsize=5)


def component_legends(ax, markers, fmt):
    h1 = [ax.plot([], [], "k" + m, ls="none", mfc="none", label=fmt(c))[0] for c, m in markers.items()]
    h2 = [ax.plot([], [], "s", color=COLOR[e], label=f"$e_n$ = {float(e):g}")[0] for e in ENS]
    ax.legend(handles=h1 + h2, ncol=2, loc="upper left")


def fig1():
    fig, axs = plt.subplots(1, 3, figsize=(11, 3.6))
    ax = axs[0]
    _, _, _, scenes = series("0.7", "phi")
    for i, s in enumerate(scenes):
        with h5py.File(os.path.join(runs, s, "v.h5")) as f:
            p = f["analysis/velocity/pdf"]
            x, dens = p["bin_center"][()], p["density"][()][:, 2]
        ok = dens > 0
        ax.semilogy(x[ok], dens[ok], "-", lw=1, color=plt.cm.viridis(i / max(1, len(scenes) - 1)),
                    label=f"φ = {s.split('_')[0][3:]}")
    ax.semilogy(x, np.exp(-x ** 2 / 2) / np.sqrt(2 * np.pi), "k--", lw=0.7, label="Gaussian")
    ax.set_ylim(1e-6, 1)
    ax.set_xlabel(r"$\delta v_z / \sigma_z$")
    ax.set_ylabel("PDF")
    ax.set_title(r"(a) $e_n$ = 0.7", loc="left")
    ax.legend(loc="lower center")
    inset(ax, [0.68, 0.66, 0.3, 0.3], "tail_slope_z", r"tail slope [1/$\sigma$]")
    for ax, key, lab, title in ((axs[1], "var_{c}/(gd)2", r"$\langle\delta v_i^2\rangle/(\dot\gamma d)^2$", "(b)"),
                                (axs[2], "kurtosis_{c}", r"excess kurtosis of $\delta v_i$", "(c)")):
        for e in ENS:
            for c, m in VCOMP.items():
                phi, v, err, _ = series(e, key.format(c=c))
                ax.errorbar(phi, v, err, fmt=m + "-", ms=4, mfc="none", lw=0.8, color=COLOR[e])
        ax.set_xlabel("solid fraction φ")
        ax.set_ylabel(lab)
        ax.set_title(title, loc="left")
        component_legends(ax, VCOMP, lambda c: f"${c}$")
    fig.tight_layout()
    save(fig, "fig1")


def fig2():
    scene = "phi0.57_en0.7"
    r = next(r for r in rows if r["scene"] == scene)
    with h5py.File(os.path.join(runs, scene, "msd.h5")) as f:
        m = f["analysis/msd"]
        s, v, unit = m["lag_strain"][1:], m["value"][1:, 1, 1], m["value"].attrs["unit"]
    fig, ax = plt.subplots(figsize=(4.5, 3.6))
    half = s <= s[-1] / 2
    ax.loglog(s[half], v[half], "k-", lw=1.2, label=r"$\langle\Delta y^2\rangle$")
    for lo, hi, key, style in ((0.01, 0.1, "alpha_yy_short", "C3--"), (1.0, 5.0, "alpha_yy_long", "C0--")):
        a = float(r[key])
        xs = np.geomspace(lo / 2, hi * 2, 20)
        y0 = np.exp(np.interp(np.log(np.sqrt(lo * hi)), np.log(s), np.log(v)))
        ax.loglog(xs, y0 * (xs / np.sqrt(lo * hi)) ** a, style, lw=1, label=f"slope {a:.2f} (strain {lo:g}–{hi:g})")
    ax.set_xlabel(r"strain $\dot\gamma\Delta t$")
    ax.set_ylabel(rf"$\langle\Delta y^2\rangle$ [{unit}]")
    ax.set_title("φ = 0.57, $e_n$ = 0.7", loc="left")
    ax.legend()
    fig.tight_layout()
    save(fig, "fig2")


def tensor_figure(name, scale, ylabel, inset_key, inset_label):
    fig, ax = plt.subplots(figsize=(5, 4))
    for e in ENS:
        for c, m in COMP.items():
            phi, v, err, _ = series(e, f"D_{c}/{scale}")
            sign = -1 if c == "xz" else 1
            ax.errorbar(phi, sign * v, err, fmt=m + "-", ms=4, mfc="none", lw=0.8, color=COLOR[e], capsize=2)
    ax.set_xlabel("solid fraction φ")
    ax.set_ylabel(ylabel)
    lo, hi = ax.get_ylim()
    ax.set_ylim(lo, lo + 1.7 * (hi - lo))  # headroom for the legend and the inset
    component_legends(ax, COMP, lambda c: "$-D_{xz}$" if c == "xz" else f"$D_{{{c}}}$")
    inset(ax, [0.62, 0.64, 0.34, 0.3], inset_key, inset_label)
    fig.tight_layout()
    save(fig, name)


def fig5():
    fig, ax = plt.subplots(figsize=(5, 4))
    _, _, _, scenes = series("0.7", "phi")
    for i, s in enumerate(scenes):
        with h5py.File(os.path.join(runs, s, "spectrum.h5")) as f:
            g = f["analysis/spectrum"]
            k, e, de, ok = g["k"][()], g["E_normalised"][()], g["E_normalised_error"][()], g["trusted"][()].astype(bool)
        col = plt.cm.viridis(i / max(1, len(scenes) - 1))
        ax.errorbar(k[ok], e[ok], de[ok], fmt="o-", ms=3, lw=1, color=col, capsize=2, label=f"φ = {s.split('_')[0][3:]}")
    ax.axhline(0, color="k", lw=0.5)
    ax.set_xscale("log")
    ax.set_xlabel(r"wavenumber $k$ [1/d]  ($2\pi/L \leq k \leq \pi/d$)")
    ax.set_ylabel(r"$E(k)/E(2\pi/L)$")
    ax.set_title("$e_n$ = 0.7", loc="left")
    lo, hi = ax.get_ylim()
    ax.set_ylim(lo, lo + 1.5 * (hi - lo))
    ax.legend(loc="lower left")
    inset(ax, [0.6, 0.64, 0.36, 0.3], "L_pairs", "integral length [d]\n(pairs, grid-free)")
    fig.tight_layout()
    save(fig, "fig5")


fig1()
fig2()
tensor_figure("fig3", "gd2", r"$D_{ij}/(\dot\gamma d^2)$", "anisotropy", "anisotropy")
tensor_figure("fig4", "dsqrtT", r"$D_{ij}/(d\sqrt{T})$", "xi", r"$\xi = D_{yy}/D_{KT}$")
fig5()
