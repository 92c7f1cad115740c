"""What `grantraj plot` draws is the document's numbers with the document's units:
figures built by tools/plot (PYTHONPATH = the build's plot-tools) and read back line by
line against h5py. Prints one line per failure.

usage: PYTHONPATH=BUILD/tools/plot-tools /usr/bin/python3 check_figures.py LAMMPS_CHAIN.h5 GENERATED_CHAIN.h5"""
import shutil
import sys

import h5py
import numpy as np

from document import Doc
from plot import draw_all
from series import series

bad = []


def check(cond, what):
    if not cond:
        bad.append(what)


def figures(path):
    doc = Doc([path])
    figs = dict(draw_all(doc))
    doc.close()
    return figs


def same(a, b):
    return len(a) == len(b) and np.array_equal(np.asarray(a, float), np.asarray(b, float))


lam, gen = sys.argv[1], sys.argv[2]
figs = figures(lam)
with h5py.File(lam, "r") as f:
    # The PDF: the x line is the stored density where positive, against the stored centres.
    p = f["analysis/velocity/pdf"]
    ax = figs["vpdf"].axes[0]
    d = p["density"][:, 0]
    line = ax.lines[0]
    check(same(line.get_ydata(), d[d > 0]) and same(line.get_xdata(), p["bin_center"][()][d > 0]), "vpdf x line")
    check(ax.get_xlabel().endswith(f"[{p['bin_center'].attrs['unit']}]"), f"vpdf x label {ax.get_xlabel()}")
    # The MSD: xx against lag strain, the unit of value on the y axis, the window D's.
    m = f["analysis/msd"]
    top, bottom = figs["msd"].axes[:2]
    x, y = top.lines[0].get_xdata(), top.lines[0].get_ydata()
    s = m["lag_strain"][()]
    idx = np.searchsorted(s, x)
    check(len(x) > 50 and same(s[idx], x) and same(np.abs(m["value"][()][idx, 0, 0]), y), "msd xx line")
    check(top.get_ylabel().endswith(f"[{m['value'].attrs['unit']}]"), f"msd y label {top.get_ylabel()}")
    w = f["analysis/diffusion/fit_strain"][()]
    span = [pt[0] for pt in top.patches[0].get_xy()] if top.patches else []
    check(span and np.isclose(min(span), w[0], rtol=1e-12) and np.isclose(max(span), w[1], rtol=1e-12),
          f"fit window shaded {span}, D's {w}")
    check(same(bottom.lines[1].get_ydata(), m["alpha"][()][idx, 1]), "alpha_yy line")
    # The spectrum's trusted edge is pi/d, d the grains' mean diameter (docs/physics.md f.5).
    ax = figs["spectrum"].axes[0]
    kt = [l.get_xdata()[0] for l in ax.lines if len(l.get_xdata()) == 2 and l.get_xdata()[0] == l.get_xdata()[1]]
    d_mean = f["particles/all/diameter"][()].mean()
    check(len(kt) == 1 and abs(kt[0] - np.pi / d_mean) < 1e-12 * np.pi / d_mean,
          f"trusted edge {kt}, pi/d = {np.pi / d_mean}")
    # R_ii(r)/R_ii(0) is 1 at r = 0 by definition, on every axis.
    ax = figs["correlation"].axes[0]
    r0 = [l.get_ydata()[0] for l in ax.lines[:3]]
    check(np.allclose(r0, 1, rtol=0, atol=1e-12), f"R_ii(0)/R_ii(0) plotted as {r0}")
    check(same(figs["q6"].axes[0].lines[0].get_ydata(), f["analysis/q6/Q6"][()]), "Q6 line")

figs = gen_figs = figures(gen)
with h5py.File(gen, "r") as f:
    ax = figs["pressure"].axes[0]
    lines = {l.get_label(): l.get_ydata() for l in ax.lines}
    p = f["observables/pressure/value"][()]
    check(same(lines["p"], p) and same(ax.lines[0].get_xdata(), f["observables/strain/value"][()]), "p line")
    check(ax.get_ylabel().endswith(f"[{f['observables/pressure/value'].attrs['unit']}]"), f"p label {ax.get_ylabel()}")
    # p = tr(virial + kinetic)/3: the plotted virial diagonal and p leave the kinetic trace.
    kin = np.trace(f["observables/pressure_kinetic/value"][()], axis1=1, axis2=2)
    rest = 3 * lines["p"] - lines["virial xx"] - lines["virial yy"] - lines["virial zz"]
    check(np.allclose(rest, kin, rtol=1e-9, atol=1e-12 * np.abs(p).max()),
          f"3p - virial diagonal vs kinetic trace: largest difference {np.abs(rest - kin).max():.3g}")
    ax = figs["regime"].axes[0]
    check(same(ax.lines[0].get_ydata(), f["observables/inertial_number/value"][()]), "inertial number line")

# A recorded steady-state start (tools/plot/document.py's STEADY_STATE) is marked on the
# series figures; a copy beside the original keeps its links.
steady = gen.replace(".h5", "_steady.h5")
shutil.copyfile(gen, steady)
with h5py.File(steady, "r+") as f:
    f.create_dataset("analysis/steady_state/start_strain", data=0.375)
doc = Doc([steady])
figs = dict(series(doc))
doc.close()
for name in ("pressure", "energy"):
    marks = [l.get_xdata()[0] for l in figs[name].axes[0].lines if l.get_label().startswith("steady from")]
    check(marks == [0.375], f"{name}: steady-state marks {marks}, not [0.375]")
# Without a record the mark is where Chodera's rule puts the series' t0 (what show prints).
import grantraj  # noqa: E402

with h5py.File(gen, "r") as f:
    p, strain = f["observables/pressure/value"][()], f["observables/strain/value"][()]
t0 = grantraj.detect_equilibration(np.ascontiguousarray(p))[0]
marks = [l.get_xdata()[0] for l in gen_figs["pressure"].axes[0].lines if l.get_label().startswith("steady from")]
check(marks == [strain[t0]], f"the computed steady-state mark {marks}, not the pressure's t0 strain {strain[t0]}")
for b in bad:
    print(b)
sys.exit(1 if bad else 0)
