#!/usr/bin/env bash
# Process-level tests of `grantraj vpdf`: the shipped LAMMPS dump through a pipe, every
# number recomputed with numpy (same z0 rule), options, export, and bad input.
# usage: test_vpdf.sh GRANTRAJ SOURCE_DIR
set -u
source "$(dirname "$0")/harness.sh"
PY=/usr/bin/python3
# pycheck DESC FILE ARGS...: runs the numpy cross-check; it prints one line per failure.
pycheck() {
  local desc=$1
  shift
  local out
  if out=$("$PY" "$T/check.py" "$@" 2>&1); then ok; else bad "$desc: $out"; fi
}

DUMP_GZ=$SRC/datasets/lammps/sheared_box/dump.sheared.gz

# The reference computation: dv per frame as grantraj::fluctuation_velocity defines it
# (z0 = <z> - <v_x>/rate, then every component's frame mean removed), pooled over the
# selected frames; moments, block errors, tail MLE and histogram counts from numpy.
cat >"$T/check.py" <<'EOF'
import sys
import h5py
import numpy as np

path, first, last, skip, blocks, u, scale = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), float(sys.argv[4]), int(sys.argv[5]), float(sys.argv[6]), float(sys.argv[7])
f = h5py.File(path, "r")
pa, ob = f["/particles/all"], f["/analysis/velocity"]
le = pa["lees_edwards"]
flow, grad = int(le["direction"][()]), int(le["normal"][()])
rate, strain = le["shear_rate/value"][()], le["strain/value"][()]
pos, vel = pa["position/value"][()], pa["velocity/value"][()]
use = [k for k in range(first, min(last, len(rate))) if abs(strain[k] - strain[0]) >= skip]
dv = []
for k in use:
    z, v = pos[k, :, grad], vel[k].copy()
    z0 = z.mean() - v[:, flow].mean() / rate[k]
    v[:, flow] -= rate[k] * (z - z0)
    dv.append(v - v.mean(axis=0))
dv = np.array(dv) * scale  # scale: the stored fluctuation_velocity test doubles dv
x = dv.reshape(-1, 3)
bad = []
def rel(name, got, want, tol):
    got, want = np.asarray(got, float), np.asarray(want, float)
    err = np.max(np.abs(got - want) / np.abs(want))
    if not err <= tol:
        bad.append(f"{name}: {got} vs numpy {want} (relative {err:.3g} > {tol:g})")

def g2(y):
    n = len(y)
    d = y - y.mean(axis=0)
    m2, m4 = (d**2).mean(axis=0), (d**4).mean(axis=0)
    return ((n * n - 1) * m4 / m2**2 - 3 * (n - 1) ** 2) / ((n - 2) * (n - 3))

n = x.shape[0]
var = x.var(axis=0, ddof=1)
if int(ob["n_samples"][()]) != n or int(ob["n_frames"][()]) != len(use):
    bad.append(f"n_samples {ob['n_samples'][()]} / n_frames {ob['n_frames'][()]} vs {n} / {len(use)}")
rel("variance", ob["variance"][()], var, 1e-12)
rel("T = mean of the variances", ob["T"][()], ob["variance"][()].mean(), 1e-15)
rel("T", ob["T"][()], var.mean(), 1e-12)
rel("excess_kurtosis", ob["excess_kurtosis"][()], g2(x), 1e-10)
try:
    import scipy.stats
    rel("excess_kurtosis vs scipy", ob["excess_kurtosis"][()], scipy.stats.kurtosis(x, axis=0, bias=False), 1e-10)
except ImportError:
    pass
# Block errors: B contiguous blocks of frames, std (ddof 1) of the block values / sqrt(B).
F = len(use)
bl = [dv[b * F // blocks:(b + 1) * F // blocks].reshape(-1, 3) for b in range(blocks)]
bv = np.array([y.var(axis=0, ddof=1) for y in bl])
bk = np.array([g2(y) for y in bl])
rel("variance_error", ob["variance_error"][()], bv.std(axis=0, ddof=1) / np.sqrt(blocks), 1e-9)
rel("excess_kurtosis_error", ob["excess_kurtosis_error"][()], bk.std(axis=0, ddof=1) / np.sqrt(blocks), 1e-9)
rel("T_error", ob["T_error"][()], bv.mean(axis=1).std(ddof=1) / np.sqrt(blocks), 1e-9)
d_mean = pa["diameter"][()].mean()
rel("variance_over_shear_scale", ob["variance_over_shear_scale"][()], var / (ob["shear_rate"][()] * d_mean) ** 2, 1e-12)
# Tail: beta = 1 / mean(|x| - u) over |x| > u, x in units of sigma.
a = np.abs((x - x.mean(axis=0)) / np.sqrt(var))
nt = (a > u).sum(axis=0)
beta = nt / np.where(a > u, a - u, 0).sum(axis=0)
if not np.array_equal(ob["n_tail"][()], nt):
    bad.append(f"n_tail {ob['n_tail'][()]} vs {nt}")
rel("tail_slope", ob["tail_slope"][()], beta, 1e-10)
rel("tail_slope_error", ob["tail_slope_error"][()], beta / np.sqrt(nt), 1e-10)
for pdf in ("pdf", "pdf_log"):
    g = ob[pdf]
    lo, hi, c, dens = g["bin_lower"][()], g["bin_upper"][()], g["count"][()], g["density"][()]
    edges = np.append(lo, hi[-1])
    if not np.array_equal(lo[1:], hi[:-1]):
        bad.append(f"{pdf}: bins are not contiguous")
    integral = (dens * (hi - lo)[:, None]).sum(axis=0)
    if not np.all(np.abs(integral - 1) < 1e-12):
        bad.append(f"{pdf}: density integrates to {integral}")
    if not np.array_equal(c.sum(axis=0) + ob["n_outside"][()], [n, n, n]):
        bad.append(f"{pdf}: counts {c.sum(axis=0)} + outside do not add up to {n}")
    # numpy's histogram uses the same [lo, hi) bins (last one closed); a sample that
    # sits within round-off of an edge may fall either side, so allow one per column.
    for i in range(3):
        h, _ = np.histogram((x[:, i] - x[:, i].mean()) / np.sqrt(var[i]), bins=edges)
        if np.abs(h - c[:, i]).sum() > 2:
            bad.append(f"{pdf} counts of component {i} differ from numpy.histogram")
for b in bad:
    print(b)
sys.exit(1 if bad else 0)
EOF

# --- the command line ---
expect 0 'Example' "help vpdf" -- "$G" help vpdf
expect 0 'grantraj import-lammps dump.gz \| grantraj vpdf \| grantraj export - velocity/pdf' "help shows the pipeline" -- "$G" vpdf --help
expect 2 'grantraj vpdf: .*--bogus' "unknown option" -- "$G" vpdf --bogus
expect 2 'grantraj vpdf: .*--blocks' "fewer than 5 blocks" -- "$G" vpdf --blocks 3
expect 2 'grantraj vpdf: .*--bins' "bad --bins" -- "$G" vpdf --bins 1

# --- the shipped dump through a pipe ---
"$G" import-lammps "$DUMP_GZ" -o "$T/run.h5"
if "$G" import-lammps "$DUMP_GZ" | "$G" vpdf -o "$T/v.h5" 2>"$T/err"; then ok; else bad "import | vpdf: $(cat "$T/err")"; fi
pycheck "numpy cross-check, all frames" "$T/v.h5" 0 1000000 0 10 2 1
out=$("$G" show "$T/v.h5")
if grep -q '/analysis/velocity/variance  *\[3\] \[(d/tau)^2\]' <<<"$out" && grep -q 'vpdf' <<<"$out" &&
  grep -q 'trajectory: 362 particles, 101 frames' <<<"$out"; then ok; else bad "show: trajectory carried, variance with unit, provenance: $out"; fi

out=$("$G" import-lammps "$DUMP_GZ" | "$G" vpdf | "$G" export - velocity/pdf)
hdr=$'bin_center[sigma]\tbin_lower[sigma]\tbin_upper[sigma]\tcount_x[1]\tcount_y[1]\tcount_z[1]\tdensity_x[1/sigma]\tdensity_y[1/sigma]\tdensity_z[1/sigma]'
if [[ $(sed -n 2p <<<"$out") == "$hdr" && $(wc -l <<<"$out") -eq 103 ]]; then ok; else bad "export velocity/pdf table: $(head -3 <<<"$out")"; fi
# The table's own numbers: the middle bin is centred at 0, and sum density * width = 1.
if [[ $(sed -n 53p <<<"$out" | cut -f1) == 0 ]] &&
  awk -F'\t' 'NR > 2 {s += $7 * ($3 - $2)} END {exit !(s > 1 - 1e-12 && s < 1 + 1e-12)}' <<<"$out"; then ok; else bad "pdf table values"; fi
out=$("$G" export "$T/v.h5" velocity/pdf_log)
if [[ $(wc -l <<<"$out") -eq 103 ]]; then ok; else bad "export velocity/pdf_log: $(head -3 <<<"$out")"; fi

# --- options ---
expect 0 '' "--frames --bins --tail-threshold --blocks" -- "$G" vpdf "$T/run.h5" --frames 10:60 --bins 21 --tail-threshold 3 --blocks 5 -o "$T/v2.h5"
pycheck "numpy cross-check, --frames 10:60 --tail-threshold 3 --blocks 5" "$T/v2.h5" 10 60 0 5 3 1
if [[ $("$G" export "$T/v2.h5" velocity/pdf | wc -l) -eq 23 ]]; then ok; else bad "--bins 21 gives 21 rows"; fi
expect 0 '' "--skip-strain" -- "$G" vpdf "$T/run.h5" --skip-strain 0.5 -o "$T/v3.h5"
pycheck "numpy cross-check, --skip-strain 0.5" "$T/v3.h5" 0 1000000 0.5 10 2 1
n3=$("$G" export "$T/v3.h5" velocity/n_frames | tail -n 1)
if [[ $n3 -gt 0 && $n3 -lt 101 ]]; then ok; else bad "--skip-strain 0.5 keeps some frames: $n3"; fi
expect 0 'error bars undefined.*3 frame\(s\) for 10 blocks' "too few frames for the blocks warns" -- \
  "$G" vpdf "$T/run.h5" --frames :3 -o "$T/v4.h5"
expect 0 '' "-q silences the warning" -- bash -c "! '$G' vpdf '$T/run.h5' --frames :3 -q -o '$T/v5.h5' 2>&1 | grep -q ."
if [[ $("$G" export "$T/v4.h5" velocity/variance_error | sed -n 3p) == nan ]]; then ok; else bad "errors NaN with too few frames"; fi

# A stored /particles/all/fluctuation_velocity (from `unshear`) is used as is: here 2 dv.
"$PY" - "$T/run.h5" "$T/dv.h5" <<'EOF'
import shutil, sys
import h5py
import numpy as np
shutil.copy(sys.argv[1], sys.argv[2])
with h5py.File(sys.argv[2], "r+") as f:
    pa = f["/particles/all"]
    le = pa["lees_edwards"]
    flow, grad, rate = int(le["direction"][()]), int(le["normal"][()]), le["shear_rate/value"][()]
    pos, vel = pa["position/value"][()], pa["velocity/value"][()]
    dv = np.empty_like(vel)
    for k in range(len(rate)):
        z, v = pos[k, :, grad], vel[k].copy()
        v[:, flow] -= rate[k] * (z - (z.mean() - v[:, flow].mean() / rate[k]))
        dv[k] = 2 * (v - v.mean(axis=0))
    pa.create_dataset("fluctuation_velocity/value", data=dv).attrs["unit"] = "d/tau"
EOF
expect 0 '' "vpdf of a stored fluctuation_velocity" -- "$G" vpdf "$T/dv.h5" -o "$T/v6.h5"
pycheck "numpy cross-check, stored fluctuation_velocity" "$T/v6.h5" 0 1000000 0 10 2 2
src=$("$PY" -c "import h5py, sys; print(h5py.File(sys.argv[1], 'r')['/analysis/velocity'].attrs['source'])" "$T/v6.h5")
if [[ $src == /particles/all/fluctuation_velocity ]]; then ok; else bad "source attribute: $src"; fi

# Running vpdf on its own output replaces /analysis/velocity (no duplicate, no error).
expect 0 '' "vpdf of a vpdf output" -- "$G" vpdf "$T/v.h5" --bins 11 -o "$T/v7.h5"
if [[ $("$G" export "$T/v7.h5" velocity/pdf | wc -l) -eq 13 ]]; then ok; else bad "vpdf replaces its observables"; fi

# --- bad input: exit 1 with a message, nothing written ---
zcat "$DUMP_GZ" | head -n $((375 + 2 * 373)) |
  awk '/^ITEM: ATOMS/ {print "ITEM: ATOMS id type x y z ix iy iz"; atoms = 1; next}
       /^ITEM:/ {atoms = 0} atoms {print $1, $2, $3, $4, $5, $6, $7, $8; next} {print}' >"$T/novel.dump"
"$G" import-lammps -q "$T/novel.dump" -o "$T/novel.h5"
expect 1 'grantraj vpdf: the trajectory has no velocities.*novel.h5' "trajectory without velocities" -- \
  "$G" vpdf "$T/novel.h5" -o "$T/o1.h5"
no_output "$T/o1.h5" "trajectory without velocities"
expect 1 'the trajectory has no velocities.*stdin' "no velocities, through a pipe" -- \
   bash -c "'$G' import-lammps -q '$T/novel.dump' | '$G' vpdf -o '$T/o2.h5'"
no_output "$T/o2.h5" "no velocities, pipe"
expect 1 'no frames left to analyse' "--skip-strain beyond the run" -- "$G" vpdf "$T/run.h5" --skip-strain 1000 -o "$T/o3.h5"
no_output "$T/o3.h5" "skip-strain"
expect 1 'no frames left to analyse' "--frames past the end" -- "$G" vpdf "$T/run.h5" --frames 200: -o "$T/o4.h5"
expect 2 "--frames: frame range wants A:B" "malformed --frames" -- "$G" vpdf "$T/run.h5" --frames 3-7 -o "$T/o5.h5"
no_output "$T/o5.h5" "malformed --frames"
expect 1 'not an HDF5' "a text file" -- "$G" vpdf "$T/novel.dump" -o "$T/o6.h5"
"$PY" -c "import h5py; h5py.File('$T/empty.h5', 'w').create_group('observables')"
expect 1 'not a grantraj/H5MD trajectory' "a document without particles" -- "$G" vpdf "$T/empty.h5" -o "$T/o7.h5"
no_output "$T/o7.h5" "a document without particles"
finish
