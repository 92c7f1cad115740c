"""Where is the flow rate-independent? The sweep's table read per phi (docs/regime.md).

usage: /usr/bin/python3 regime_summary.py rates.tsv OUT.md
For each phi and each of D_yy/(rate d^2), D_xx/(rate d^2), D_zz/(rate d^2) and
T/(rate d)^2: every rate's value, its z against the slowest analysed run of that phi
(the difference over the quadrature sum of both errors), and the range of rates whose
|z| < 2. Then the regime columns (I, p d/kn, p/(rho d^2 rate^2), Z) per rate.
"""
import math
import sys

from plot_regime import num, read

QUANTITIES = ["D_yy/gd2", "T/(gd)2", "D_xx/gd2", "D_zz/gd2"]


def z(a, b, col):
    ea, eb = num(a, col + "_err"), num(b, col + "_err")
    s = math.hypot(ea, eb)
    return (num(a, col) - num(b, col)) / s if s > 0 else math.nan


def agreeing_range(rows, ref, col):
    """The contiguous rates from the reference upwards with |z| < 2."""
    ok = []
    for r in sorted(rows, key=lambda r: num(r, "shear_rate")):
        zz = 0.0 if r is ref else z(r, ref, col)
        if not math.isfinite(zz) or abs(zz) >= 2:
            break
        ok.append(num(r, "shear_rate"))
    return (min(ok), max(ok)) if ok else None


def phi_section(phi, rows):
    rows = sorted(rows, key=lambda r: num(r, "shear_rate"))
    analysed = [r for r in rows if math.isfinite(num(r, "D_yy/gd2"))]
    out = [f"### φ = {phi:.3g}", ""]
    if not analysed:
        return out + ["no analysed run yet", ""]
    ref = analysed[0]
    out.append(f"Reference: the slowest analysed run, rate {num(ref, 'shear_rate'):g} "
               f"(production strain {num(ref, 'strain'):.3g}, {ref.get('blocks', '?')} blocks).")
    out.append("")
    out.append("| rate | " + " | ".join(f"{q} (z)" for q in QUANTITIES) + " |")
    out.append("|---|" + "---|" * len(QUANTITIES))
    for r in analysed:
        cells = []
        for q in QUANTITIES:
            zz = z(r, ref, q) if r is not ref else 0.0
            cells.append(f"{num(r, q):.4g} ± {num(r, q + '_err'):.2g} ({zz:+.1f})")
        out.append(f"| {num(r, 'shear_rate'):g} | " + " | ".join(cells) + " |")
    out.append("")
    for q in QUANTITIES[:2]:
        rng = agreeing_range(analysed, ref, q)
        text = f"{rng[0]:g} … {rng[1]:g}" if rng else "none"
        out.append(f"- {q} within 2σ of the reference from the slowest rate up to: {text}")
    out.append("")
    out.append("| rate | I | p d/kn | p/(ρd²γ̇²) | Z | overlap/d mean | largest | CPU s (generate) |")
    out.append("|---|---|---|---|---|---|---|---|")
    for r in rows:
        out.append(f"| {num(r, 'shear_rate'):g} | {num(r, 'I'):.3g} | {num(r, 'kappa'):.3g} | "
                   f"{num(r, 'p/rhod2g2'):.4g} ± {num(r, 'p/rhod2g2_err'):.2g} | {num(r, 'coordination'):.3g} | "
                   f"{num(r, 'overlap_mean'):.3g} | {num(r, 'overlap_max'):.3g} | {num(r, 'cpu_generate_s'):.0f} |")
    out.append("")
    return out


def main(tsv, out):
    rows = read(tsv)
    lines = [f"# The shear-rate sweep, read per φ", "",
             f"Written by `datasets/regime_summary.py` from `{tsv}` (`make -C datasets rates`); "
             "z is a difference over the quadrature sum of both block errors.", ""]
    for phi in sorted({num(r, "phi") for r in rows}):
        lines += phi_section(phi, [r for r in rows if num(r, "phi") == phi])
    with open(out, "w") as f:
        f.write("\n".join(lines))


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
