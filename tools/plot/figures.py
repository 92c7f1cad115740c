"""The figures of the analysis results, one function each: it takes a Doc and returns
[(name, figure)], empty when the document lacks that result."""
import numpy as np

from document import label, unit
from style import figure

AXES = "xyz"


def log_subsample(x, n=400):
    """Indices of at most about n points spread evenly in log x (x > 0, ascending): a
    curve of thousands of lags looks the same and its SVG stays small."""
    if len(x) <= n:
        return np.arange(len(x))
    grid = np.geomspace(x[0], x[-1], n)
    return np.unique(np.clip(np.searchsorted(x, grid), 0, len(x) - 1))


def fit_window(doc, use_strain):
    d = doc.result("diffusion")
    name = "fit_strain" if use_strain else "fit_time"
    if d is None or name not in d:
        return None
    w = d[name][()]
    return (float(w[0]), float(w[1])) if w[1] > w[0] else None


def msd(doc):
    g = doc.result("msd")
    if g is None or "value" not in g or "lag_strain" not in g:
        return []
    v = g["value"][()]
    s, t = g["lag_strain"][()], g["lag_time"][()]
    use_strain = np.nanmax(s) > 0  # an unsheared run has no strain: lag time
    x, xl = (s, label("lag strain", unit(g["lag_strain"]))) if use_strain else (t, label("lag time", unit(g["lag_time"])))
    keep = np.flatnonzero(x > 0)
    keep = keep[log_subsample(x[keep])]
    fig, (top, bottom) = figure(2, sharex=True)
    for (i, j), name in [((0, 0), "xx"), ((1, 1), "yy"), ((2, 2), "zz"), ((0, 2), "|xz|")]:
        y = np.abs(v[keep, i, j])
        ok = y > 0
        top.loglog(x[keep][ok], y[ok], label=name)
    top.set_ylabel(label("MSD $\\langle\\Delta u_i \\Delta u_j\\rangle$", unit(g["value"])))
    top.legend(loc="upper left")
    if "alpha" in g:
        a = g["alpha"][()]
        for d in range(3):
            bottom.semilogx(x[keep], a[keep, d], label=f"$\\alpha_{{{AXES[d]}{AXES[d]}}}$")
        for ref in (1, 2):
            bottom.axhline(ref, color="k", lw=0.6, ls=":")
        bottom.set_ylim(0, 2.3)
        bottom.set_ylabel(label("$\\alpha$ = d ln MSD / d ln lag", unit(g["alpha"])))
        bottom.legend(loc="lower left", ncol=3)
    w = fit_window(doc, use_strain)
    if w:
        for ax in (top, bottom):
            ax.axvspan(*w, color="0.85", zorder=0, label="D fit window" if ax is top else None)
        top.legend(loc="upper left")
    bottom.set_xlabel(xl)
    return [("msd", fig)]


def diffusion(doc):
    g = doc.result("diffusion")
    if g is None or "D" not in g:
        return []
    D = g["D"][()]
    E = g["D_error"][()] if "D_error" in g else np.zeros((3, 3))
    pairs = [(0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)]
    fig, ax = figure()
    ax.errorbar(range(6), [D[p] for p in pairs], [E[p] for p in pairs], fmt="o", capsize=3, label="$D_{ij}$")
    names = ["$D_{" + AXES[i] + AXES[j] + "}$" for i, j in pairs]
    if "eigenvalues" in g:
        ev = g["eigenvalues"][()]
        ee = g["eigenvalues_error"][()] if "eigenvalues_error" in g else np.zeros(3)
        ax.errorbar(range(7, 10), ev, ee, fmt="s", capsize=3, color="C1", label="eigenvalues")
        names += ["", "$\\lambda_1$", "$\\lambda_2$", "$\\lambda_3$"]
    ax.set_xticks(range(len(names)))
    ax.set_xticklabels(names)
    ax.axhline(0, color="k", lw=0.6)
    ax.set_ylabel(label("D", unit(g["D"])))
    ax.legend()
    out = [("diffusion", fig)]
    b = doc.result("diffusion_by_diameter")
    if b is not None and "D" in b:
        edges, Db = b["bin_edges"][()], b["D"][()]
        Eb = b["D_error"][()] if "D_error" in b else np.zeros_like(Db)
        c = 0.5 * (edges[1:] + edges[:-1])
        fig, ax = figure()
        for d in range(3):
            ax.errorbar(c, Db[:, d, d], Eb[:, d, d], fmt="o-", capsize=3, label=f"$D_{{{AXES[d]}{AXES[d]}}}$")
        ax.set_xlabel(label("diameter", unit(b["bin_edges"])))
        ax.set_ylabel(label("D", unit(b["D"])))
        ax.legend()
        out.append(("diffusion_by_diameter", fig))
    return out


def _pdf(g, title):
    x, dens = g["bin_center"][()], g["density"][()]
    fig, ax = figure()
    for d in range(3):
        ok = dens[:, d] > 0
        ax.semilogy(x[ok], dens[ok, d], ".-", ms=3, lw=0.8, label=f"$\\delta v_{AXES[d]}$")
    xs = np.linspace(x.min(), x.max(), 400)
    ax.semilogy(xs, np.exp(-xs**2 / 2) / np.sqrt(2 * np.pi), "k--", lw=0.8, label="Gaussian")
    positive = dens[dens > 0]
    ax.set_ylim(max(positive.min() / 2, 1e-8) if positive.size else 1e-6, 1)
    ax.set_xlabel(label("$\\delta v_i / \\sigma_i$", unit(g["bin_center"])))
    ax.set_ylabel(label("PDF", unit(g["density"])))
    ax.set_title(title, fontsize=9)
    ax.legend()
    return fig


def vpdf(doc):
    g = doc.result("velocity")
    if g is None:
        return []
    out = []
    if "pdf" in g and "density" in g["pdf"]:
        out.append(("vpdf", _pdf(g["pdf"], "equal bins")))
    if "pdf_log" in g and "density" in g["pdf_log"]:
        out.append(("vpdf_tails", _pdf(g["pdf_log"], "log-spaced bins (the tails)")))
    return out


def spectrum(doc):
    g = doc.result("spectrum")
    if g is None or "E_normalised" not in g:
        return []
    k, e = g["k"][()], g["E_normalised"][()]
    de = g["E_normalised_error"][()] if "E_normalised_error" in g else np.zeros_like(e)
    ok = g["trusted"][()].astype(bool) if "trusted" in g else np.ones(k.shape, bool)
    fig, ax = figure()
    ax.errorbar(k[ok], e[ok], de[ok], fmt="o-", ms=4, capsize=2, label="trusted")
    ax.plot(k[~ok], e[~ok], "o", mfc="none", ms=4, color="C0", label="beyond the trusted k")
    if "k_trusted" in g:
        kt = float(np.ravel(g["k_trusted"][()])[0])
        ax.axvspan(kt, k.max() * 1.1, color="0.9", zorder=0)
        ax.axvline(kt, color="k", lw=0.6, ls=":")
    ax.axhline(0, color="k", lw=0.5)
    ax.set_xscale("log")
    ax.set_xlabel(label("k", unit(g["k"])))
    ax.set_ylabel(label("E(k) / E(2$\\pi$/L)", unit(g["E_normalised"])))
    ax.legend()
    return [("spectrum", fig)]


def correlation(doc):
    out = []
    g = doc.result("integral_length")
    if g is not None and "coefficient" in g:
        r, c = g["r"][()], g["coefficient"][()]
        fig, ax = figure()
        for i in range(3):
            ax.plot(r, c[:, i, i], ".-", ms=3, label=f"$R_{{{AXES[i]}{AXES[i]}}}(r\\,\\hat {AXES[i]})$")
        ax.axhline(0, color="k", lw=0.5)
        ax.set_xlabel(label("r", unit(g["r"])))
        ax.set_ylabel(label("$R_{ii}(r)/R_{ii}(0)$", unit(g["coefficient"])))
        ax.legend()
        out.append(("correlation", fig))
    g = doc.result("pair_correlation")
    if g is not None and "f" in g:
        r = g["r"][()]
        fig, ax = figure()
        for name, lab in (("f", "total"), ("f_longitudinal", "longitudinal"), ("f_transverse", "transverse")):
            if name in g:
                ax.plot(r, g[name][()], ".-", ms=3, label=lab)
        ax.axhline(0, color="k", lw=0.5)
        ax.set_xlabel(label("r", unit(g["r"])))
        ax.set_ylabel(label("pair correlation f(r)", unit(g["f"])))
        ax.legend()
        out.append(("pair_correlation", fig))
    return out


def bond_order(doc):
    out = []
    for name in doc.q_results():
        g = doc.result(name)
        Q = f"Q{name[1:]}"
        if Q not in g:
            continue
        if "strain" in g:
            x, xl = g["strain"][()], label("strain", unit(g["strain"]))
        elif "time" in g:
            x, xl = g["time"][()], label("time", unit(g["time"]))
        else:
            x, xl = np.arange(len(g[Q])), "frame"
        fig, (top, bottom) = figure(2, sharex=True)
        top.plot(x, g[Q][()], ".-", ms=3, label=f"$Q_{{{name[1:]}}}$")
        if f"{Q}_random" in g:
            top.plot(x, g[f"{Q}_random"][()], "k--", lw=0.8, label="no order")
        top.set_ylabel(label(f"$Q_{{{name[1:]}}}$", unit(g[Q])))
        top.legend()
        m = f"{name}_mean"
        if m in g:
            sd = g[f"{name}_std"][()] if f"{name}_std" in g else 0
            bottom.plot(x, g[m][()], ".-", ms=3, color="C1", label="mean local $q$")
            bottom.fill_between(x, g[m][()] - sd, g[m][()] + sd, color="C1", alpha=0.2, label="$\\pm$ std")
            bottom.set_ylabel(label(f"$q_{{{name[1:]}}}(i)$", unit(g[m])))
            bottom.legend()
        bottom.set_xlabel(xl)
        out.append((name, fig))
    return out


# In the order a reader checks them (the README's question list).
ANALYSIS_FIGURES = [msd, diffusion, vpdf, spectrum, correlation, bond_order]
