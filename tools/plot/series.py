"""The generator's per-frame series against strain (docs/file-format.md, "The generator's
documents"), with the steady-state start where a document records one. Each figure is a
row of SERIES_FIGURES: to draw a new series, add it there."""
import numpy as np

from document import label, unit
from style import figure

# (figure name, panels); a panel: (y label, yscale, [(series, component or None, legend)]).
# A component picks one element of a [T][3][3] series. Absent series are skipped, a
# panel without any is left out, and a figure without panels is not drawn.
SERIES_FIGURES = [
    ("pressure", [
        ("pressure", "linear", [("pressure", None, "p"), ("pressure_virial", (0, 0), "virial xx"),
                                ("pressure_virial", (1, 1), "virial yy"), ("pressure_virial", (2, 2), "virial zz"),
                                ("pressure_virial", (0, 2), "virial xz")]),
    ]),
    ("contacts", [
        ("coordination Z", "linear", [("coordination", None, "Z")]),
        ("fraction", "linear", [("sliding_fraction", None, "sliding contacts")]),
    ]),
    ("energy", [
        ("energy", "log", [("kinetic_energy", None, "kinetic (fluctuations)"), ("rotational_energy", None, "rotational"),
                           ("elastic_energy", None, "elastic")]),
    ]),
    ("regime", [
        ("number", "log", [("inertial_number", None, "inertial number I"),
                           ("stiffness_number", None, "stiffness $p d/k_n$")]),
        ("overlap / d", "log", [("mean_overlap", None, "mean overlap"), ("max_overlap", None, "largest overlap")]),
    ]),
]


def _panel_lines(doc, lines, n):
    got = []
    for name, comp, legend in lines:
        ds = doc.series(name)
        if ds is None:
            continue
        v = ds[()]
        v = v[(slice(None),) + comp] if comp is not None else v
        if v.ndim != 1 or len(v) != n:
            continue
        got.append((name, legend, v, unit(ds)))
    return got


def detected_start(values, strain):
    """Where the series becomes steady by Chodera's rule, as `grantraj show` says
    (docs/physics.md m), through the Python module; None without it or on a series too
    short. As the strain of frame t0, the figures' axis."""
    try:
        import grantraj
    except ImportError:
        return None
    try:
        t0, _g, _n = grantraj.detect_equilibration(np.ascontiguousarray(values, dtype=np.float64))
    except (ValueError, grantraj.DataError):
        return None
    return float(strain[t0])


def series_figure(doc, name, panels, x, xl):
    drawn = [(p, _panel_lines(doc, p[2], len(x))) for p in panels]
    drawn = [(p, lines) for p, lines in drawn if lines]
    if not drawn:
        return None
    fig, axes = figure(len(drawn), sharex=True)
    axes = np.atleast_1d(axes)
    for ax, ((ylab, scale, _), lines) in zip(axes, drawn):
        for _name, legend, v, _u in lines:
            if scale == "log" and not np.any(v > 0):
                continue
            ax.plot(x, v, lw=0.9, label=legend)
        ax.set_yscale(scale if all(np.any(v > 0) for *_, v, _u in lines) else "linear")
        ax.set_ylabel(label(ylab, lines[0][3]))
        start = doc.steady_start(lines[0][0])
        if start is None and xl.startswith("strain"):
            start = detected_start(lines[0][2], x)
        if start is not None:
            ax.axvline(start, color="k", lw=0.8, ls="--", label=f"steady from {start:.3g}")
        ax.legend(fontsize=7)
    axes[-1].set_xlabel(xl)
    return fig


def series(doc):
    x, xl = doc.series_axis()
    if x is None:
        return []
    out = []
    for name, panels in SERIES_FIGURES:
        fig = series_figure(doc, name, panels, x, xl)
        if fig is not None:
            out.append((name, fig))
    return out
