"""The shear-rate sweep's table: one row per finished run (datasets/regime.mk).

usage: /usr/bin/python3 regime_table.py [--keep] OUT.tsv RUN_DIR...
--keep: OUT.tsv's rows of runs not finished among RUN_DIR stay (a table grown run by run,
or on a machine that holds only some of the runs). Each RUN_DIR holds run.h5 (generate) and, when analysed, kt.h5 (unshear | vpdf |
msd-tensor | ktcompare) and the GNU time records *.time. A run still going (no run.h5)
is listed on stderr and left out; a run without kt.h5 gets its regime columns only.
Columns and units: docs/regime.md.
"""
import math
import os
import sys

import h5py
import numpy as np

from paper_table import fmt, time_record_cpu

AX = "xyz"


def frame_series(f, name):
    return f[f"observables/{name}/value"][()]


def regime_columns(f):
    """Frame means of the generator's regime series (docs/physics.md)."""
    row = {}
    for key, name in (("coordination", "coordination"), ("p", "pressure"), ("I", "inertial_number"),
                      ("kappa", "stiffness_number"), ("p/rhod2g2", "scaled_pressure"),
                      ("overlap_mean", "mean_overlap")):
        v = frame_series(f, name)
        row[key] = float(np.mean(v))
        # The error of a frame mean from 5 contiguous blocks (frames are correlated).
        blocks = np.array_split(v, 5)
        row[key + "_err"] = float(np.std([b.mean() for b in blocks], ddof=1) / math.sqrt(len(blocks)))
    row["overlap_max"] = float(np.max(frame_series(f, "max_overlap")))
    return row


def analysis_columns(f):
    kt, dif, vel = f["analysis/kinetic_theory"], f["analysis/diffusion"], f["analysis/velocity"]
    row = {}
    Ds, Dse = kt["D_over_shear_scale"][()], kt["D_over_shear_scale_error"][()]
    for a, b in ((0, 0), (1, 1), (2, 2), (0, 2)):
        n = AX[a] + AX[b]
        row[f"D_{n}/gd2"], row[f"D_{n}/gd2_err"] = float(Ds[a, b]), float(Dse[a, b])
    for i, c in enumerate(AX):
        s = float(vel["variance_over_shear_scale"][i])
        row[f"var_{c}/(gd)2"] = s
        row[f"var_{c}/(gd)2_err"] = float(vel["variance_error"][i] / vel["variance"][i] * s)
    t_scale = float(vel["variance_over_shear_scale"][0] / vel["variance"][0])
    row["T/(gd)2"], row["T/(gd)2_err"] = float(vel["T"][()]) * t_scale, float(vel["T_error"][()]) * t_scale
    for i, c in enumerate(AX):
        row[f"G2_{c}"], row[f"G2_{c}_err"] = float(vel["excess_kurtosis"][i]), float(vel["excess_kurtosis_error"][i])
    row["fit_strain"] = "{:g}-{:g}".format(*dif["fit_strain"][()])
    row["blocks"] = int(dif["blocks"][()])
    return row


def cpu_seconds(run_dir, names):
    return sum(time_record_cpu(os.path.join(run_dir, n + ".time")) or 0.0 for n in names)


def run_row(run_dir):
    with h5py.File(os.path.join(run_dir, "run.h5")) as f:
        sc = f["parameters/scene"]
        strain = frame_series(f, "strain")
        row = {"phi": float(sc["phi"][()]), "shear_rate": float(sc["shear_rate"][()]),
               "N": f["particles/all/position/value"].shape[1], "frames": len(strain),
               "prep_strain": float(strain[0]), "strain": float(strain[-1] - strain[0]),
               "steps": int(f["observables/strain/step"][-1])}
        row.update(regime_columns(f))
    # A run still going, analysed as far as it got (regime.mk's rates-partial).
    row["partial"] = int(os.path.basename(os.path.normpath(run_dir)) == "partial")
    row["cpu_generate_s"] = cpu_seconds(run_dir, ["run.h5"])
    kt = os.path.join(run_dir, "kt.h5")
    if os.path.exists(kt):
        with h5py.File(kt) as f:
            row.update(analysis_columns(f))
        row["cpu_analysis_s"] = cpu_seconds(run_dir, ["u.h5", "v.h5", "msd.h5", "kt.h5"])
    return row


def kept_rows(out, rows):
    """OUT's rows whose (phi, shear rate, partial) no new row has, as strings."""
    if not os.path.exists(out):
        return []
    lines = [l.rstrip("\n").split("\t") for l in open(out) if l.strip()]
    old = [dict(zip(lines[0], l)) for l in lines[1:]]
    key = lambda r: (round(float(r["phi"]), 4), float(r["shear_rate"]), int(float(r.get("partial") or 0)))  # noqa: E731
    new = {key(r) for r in rows}
    return [r for r in old if key(r) not in new]


def main(out, run_dirs, keep):
    rows = []
    for d in run_dirs:
        if not os.path.exists(os.path.join(d, "run.h5")):
            print(f"regime_table: {d}: not finished (no run.h5), left out", file=sys.stderr)
            continue
        rows.append(run_row(d))
    old = kept_rows(out, rows) if keep else []
    rows += old
    if not rows:
        sys.exit("regime_table: no finished run")
    rows.sort(key=lambda r: (float(r["phi"]), float(r["shear_rate"])))
    cols = []
    for r in rows:
        cols += [k for k in r if k not in cols]
    with open(out, "w") as f:
        f.write("\t".join(cols) + "\n")
        for r in rows:
            f.write("\t".join((r[k] if isinstance(r[k], str) else fmt(r[k])) if k in r else "" for k in cols) + "\n")
    print(f"regime_table: {len(rows) - len(old)} runs, {len(old)} rows kept -> {out}", file=sys.stderr)


if __name__ == "__main__":
    args = sys.argv[1:]
    keep = bool(args) and args[0] == "--keep"
    args = args[1:] if keep else args
    if len(args) < 2:
        sys.exit(__doc__)
    main(args[0], args[1:], keep)
