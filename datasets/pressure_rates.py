"""The pressure-held series' shear rates: for each phi, the rate at which p equals the
target pressure (that of phi = 0.55, e_n = 0.7 at the paper's rate 1e-3).

usage: /usr/bin/python3 pressure_rates.py PAPER_RESULTS.tsv RATES.tsv OUT.tsv PHI...
p(rate) at a phi comes from the sweep (RATES.tsv, datasets/regime.mk) where it has that
phi, interpolated linearly in log p against log rate; elsewhere from the campaign's point
at 1e-3 (PAPER_RESULTS.tsv) with Bagnold's p ~ rate^2. Where the sweep's pressure never
falls to the target (a quasi-static floor), the row says so and takes the slowest rate
the sweep has: that phi cannot flow at the target pressure.
"""
import math
import sys


def read_tsv(path):
    with open(path) as f:
        lines = [line for line in f if not line.startswith("#")]
    head = lines[0].rstrip("\n").split("\t")
    return [dict(zip(head, line.rstrip("\n").split("\t"))) for line in lines[1:] if line.strip()]


def paper_pressure(rows, phi, en="0.7"):
    for r in rows:
        if r["scene"] == f"phi{phi}_en{en}":
            return float(r["pressure"]), float(r["shear_rate"])
    raise SystemExit(f"pressure_rates: no scene phi{phi}_en{en} in the campaign table")


def rate_for(sweep, phi, target):
    """(rate, how) from the sweep's p(rate) at phi, or None when the sweep lacks phi."""
    pts = sorted((float(r["shear_rate"]), float(r["p"])) for r in sweep if abs(float(r["phi"]) - float(phi)) < 1e-3)
    if len(pts) < 2:
        return None
    for (g0, p0), (g1, p1) in zip(pts, pts[1:]):
        if min(p0, p1) <= target <= max(p0, p1) and p0 != p1:
            s = (math.log(target) - math.log(p0)) / (math.log(p1) - math.log(p0))
            return math.exp(math.log(g0) + s * (math.log(g1) - math.log(g0))), "sweep, interpolated"
    if target < pts[0][1]:
        return pts[0][0], f"unreachable: p >= {pts[0][1]:.3g} at the slowest swept rate"
    g, p = pts[-1]
    return g * math.sqrt(target / p), "sweep, Bagnold beyond its fastest rate"


def main(paper_tsv, rates_tsv, out, phis):
    paper = read_tsv(paper_tsv)
    sweep = read_tsv(rates_tsv) if rates_tsv != "-" else []
    target, _ = paper_pressure(paper, "0.55")
    with open(out, "w") as f:
        f.write(f"# target pressure {target:.6g} m/(d tau^2): phi 0.55, e_n 0.7, rate 1e-3 "
                f"({paper_tsv}); written by datasets/pressure_rates.py\n")
        f.write("phi\tshear_rate\thow\n")
        for phi in phis:
            found = rate_for(sweep, phi, target)
            if found is None:
                p, g = paper_pressure(paper, phi)
                found = g * math.sqrt(target / p), "campaign at 1e-3, Bagnold"
            # Three significant digits: a rate a scene file can state.
            f.write(f"{phi}\t{float(f'{found[0]:.3g}'):g}\t{found[1]}\n")


if __name__ == "__main__":
    if len(sys.argv) < 5:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4:])
