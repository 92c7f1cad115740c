"""The main results of each run, for a comparison table, and a figure per quantity
against phi (one line per restitution coefficient) when the runs are a campaign."""
import numpy as np

from document import label, unit
from style import figure


def _tensor(doc, group, name, i, j):
    g = doc.result(group)
    if g is None or name not in g:
        return None
    e = g[name + "_error"][()][i, j] if name + "_error" in g else None
    return float(g[name][()][i, j]), e, unit(g[name])


def _scalar(doc, group, name, index=None):
    g = doc.result(group)
    if g is None or name not in g:
        return None
    v = g[name][()]
    err = g[name + "_error"][()] if name + "_error" in g else None
    if index is not None:
        v, err = v[index], (err[index] if err is not None else None)
    return float(np.ravel(v)[0]), (float(np.ravel(err)[0]) if err is not None else None), unit(g[name])


def _frame_mean(doc, series):
    ds = doc.series(series)
    return (float(np.mean(ds[()])), None, unit(ds)) if ds is not None and ds.ndim == 1 else None


def _q6_mean(doc):
    g = doc.result("q6")
    return (float(np.mean(g["Q6"][()])), None, unit(g["Q6"])) if g is not None and "Q6" in g else None


def _parameter(doc, group, name, *scene):
    got = _scalar(doc, group, name)
    if got is None:
        v = doc.parameter(*scene)
        got = (v, None, "1") if v is not None else None
    return got


# (key, figure label, table label, reader): a reader returns (value, error or None, unit) or None.
QUANTITIES = [
    ("phi", "$\\phi$", "phi", lambda d: _parameter(d, "kinetic_theory", "phi", "phi", "particles/phi")),
    ("e_n", "$e_n$", "e_n", lambda d: _parameter(d, "kinetic_theory", "restitution", "restitution", "contact/en")),
    ("D_xx", "$D_{xx}$", "D_xx", lambda d: _tensor(d, "diffusion", "D", 0, 0)),
    ("D_yy", "$D_{yy}$", "D_yy", lambda d: _tensor(d, "diffusion", "D", 1, 1)),
    ("D_zz", "$D_{zz}$", "D_zz", lambda d: _tensor(d, "diffusion", "D", 2, 2)),
    ("D_xz", "$D_{xz}$", "D_xz", lambda d: _tensor(d, "diffusion", "D", 0, 2)),
    ("xi", "$\\xi = D_{yy}/D_{KT}$", "xi = D_yy/D_KT", lambda d: _scalar(d, "kinetic_theory", "xi")),
    ("T", "T", "T", lambda d: _scalar(d, "velocity", "T")),
    ("kurtosis_y", "excess kurtosis $\\delta v_y$", "excess kurtosis dv_y", lambda d: _scalar(d, "velocity", "excess_kurtosis", 1)),
    ("L_iso", "integral length (isotropic)", "integral length (isotropic)", lambda d: _scalar(d, "integral_length", "isotropic")),
    ("Q6", "mean $Q_6$", "mean Q6", _q6_mean),
    ("Z", "mean coordination", "mean Z", lambda d: _frame_mean(d, "coordination")),
    ("p", "mean pressure", "mean p", lambda d: _frame_mean(d, "pressure")),
    ("I", "mean inertial number", "mean I", lambda d: _frame_mean(d, "inertial_number")),
]


def main_results(doc):
    """{key: (value, error, unit)} of the quantities the document has."""
    out = {}
    for key, _lab, _plain, read in QUANTITIES:
        got = read(doc)
        if got is not None and np.isfinite(got[0]):
            out[key] = got
    return out


def against_phi(results):
    """[(key, figure)]: each quantity that two or more runs have, against phi."""
    figs = []
    runs = [r for r in results if "phi" in r]
    for key, lab, _plain, _read in QUANTITIES[2:]:
        have = [r for r in runs if key in r]
        if len(have) < 2:
            continue
        fig, ax = figure()
        ens = sorted({r["e_n"][0] if "e_n" in r else float("nan") for r in have}, key=lambda e: (np.isnan(e), e))
        for e in ens:
            pts = sorted((r["phi"][0], r[key][0], r[key][1] or 0.0) for r in have
                         if (r["e_n"][0] if "e_n" in r else float("nan")) == e or (np.isnan(e) and "e_n" not in r))
            x, y, err = (np.array(c) for c in zip(*pts))
            ax.errorbar(x, y, err, fmt="o-", ms=4, capsize=2, label=f"$e_n$ = {e:g}" if np.isfinite(e) else None)
        ax.set_xlabel(label("$\\phi$", "1"))
        ax.set_ylabel(label(lab, have[0][key][2]))
        if any(np.isfinite(e) for e in ens):
            ax.legend()
        figs.append((f"vs_phi_{key}", fig))
    return figs
