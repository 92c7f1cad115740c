#!/usr/bin/python3
"""grantraj plot DOC [-o DIR]: every result the document holds, drawn as PNG and SVG.

Figures (each drawn when the document has its result; units from the datasets):
  msd                   MSD tensor (xx, yy, zz, |xz|) on log-log axes against lag strain
                        (lag time for an unsheared run), the local exponent alpha(lag)
                        below, D's fit window shaded
  diffusion             D_ij and the eigenvalues with their block errors
  diffusion_by_diameter D_ii per diameter bin (msd-tensor --diameter-bins)
  vpdf, vpdf_tails      delta-v PDFs (equal and log-spaced bins) on a log scale, with the
                        unit Gaussian
  spectrum              E(k)/E(2 pi/L), the trusted shells filled, k > pi/d shaded
  correlation           R_ii(r e_i)/R_ii(0) (integral-length)
  pair_correlation      f(r), longitudinal, transverse (integral-length --pairs)
  q6                    Q6 and its no-order level per frame, the local q6 below
  pressure, contacts, energy, regime
                        the generator's per-frame series against strain, with the
                        steady-state start where the document records one
Writes DIR/NAME.png and DIR/NAME.svg, the same bytes for the same document. Exit 1
when the document holds nothing to plot (a bare trajectory) or cannot be read.

Example:
  grantraj import-lammps dump.gz | grantraj unshear | grantraj vpdf -o v.h5
  grantraj plot v.h5 -o figures      # figures/vpdf.png, vpdf_tails.png (+ .svg)
"""
import os
import sys

import cli


def draw_all(doc):
    """[(name, figure)] of every result of doc, in reading order."""
    from figures import ANALYSIS_FIGURES
    from series import series

    out = []
    for draw in ANALYSIS_FIGURES + [series]:
        out += draw(doc)
    return out


def nothing_to_plot(path):
    return cli.DataError("nothing to plot: no analysis result (/analysis/NAME) or per-frame series "
                         "(/observables/NAME)", path)


def main():
    p = cli.Parser("plot", description=__doc__.split("\n", 1)[1])
    p.add_argument("input", metavar="DOC", help="a grantraj document")
    p.add_argument("-o", "--output", metavar="DIR", default=".", help="directory for the figures (default .)")
    p.add_argument("--format", default="png,svg", help="comma-separated: png, svg (default png,svg)")
    p.add_argument("-q", "--quiet", action="store_true", help="do not list the figures written")
    a = p.parse_args()
    formats = [f for f in a.format.split(",") if f]
    if not formats or any(f not in ("png", "svg") for f in formats):
        p.error(f"--format {a.format}: png, svg or both")
    from document import Doc
    from style import save

    doc = Doc([a.input])
    figs = draw_all(doc)
    doc.close()
    if not figs:
        raise nothing_to_plot(a.input)
    try:
        os.makedirs(a.output, exist_ok=True)
    except OSError as e:
        raise cli.DataError(f"cannot make the directory ({e.strerror})", a.output)
    written = []
    # Each file is written under a temporary name and renamed: no half-written figure.
    for name, fig in figs:
        tmp = os.path.join(a.output, f".{name}.tmp-{os.getpid()}")
        try:
            for path in save(fig, tmp, formats):
                final = os.path.join(a.output, name + path[len(tmp):])
                os.replace(path, final)
                written.append(final)
        except OSError as e:
            raise cli.DataError(f"cannot write ({e.strerror})", os.path.join(a.output, name))
    if not a.quiet:
        print("figures:", " ".join(written))


if __name__ == "__main__":
    cli.run("plot", main)
