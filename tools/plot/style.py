"""Deterministic matplotlib output: the same document gives the same PNG and SVG bytes
(fixed fonts and hash salt, no dates or software versions in the files)."""
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

RC = {
    "font.family": "DejaVu Sans",  # matplotlib's bundled font: no dependence on the system's
    "font.size": 9,
    "svg.fonttype": "path",  # glyphs as paths: the SVG renders alike in every browser
    "svg.hashsalt": "grantraj",  # ids in the SVG from the content, not a random salt
    "path.simplify": True,
    "axes.grid": True,
    "grid.alpha": 0.3,
    "legend.fontsize": 8,
    "figure.dpi": 100,
    "figure.max_open_warning": 0,  # plot draws every figure before writing any
}
SIZE = (5.0, 3.6)  # inches, one panel
SIZE2 = (5.0, 5.2)  # two stacked panels


def figure(panels=1, **kw):
    plt.rcParams.update(RC)
    fig, ax = plt.subplots(panels, 1, figsize=SIZE if panels == 1 else SIZE2, squeeze=True, **kw)
    return fig, ax


def save(fig, stem, formats):
    """Writes STEM.FORMAT for each format (png, svg); returns the paths."""
    paths = []
    fig.tight_layout()
    for fmt in formats:
        path = f"{stem}.{fmt}"
        meta = {"Date": None} if fmt == "svg" else {"Software": None}
        fig.savefig(path, format=fmt, dpi=120, metadata=meta)
        paths.append(path)
    plt.close(fig)
    return paths


def svg_text(fig):
    """The figure as SVG text (for a page), deterministic as save()'s."""
    import io

    buf = io.StringIO()
    fig.tight_layout()
    fig.savefig(buf, format="svg", metadata={"Date": None})
    plt.close(fig)
    return buf.getvalue()
