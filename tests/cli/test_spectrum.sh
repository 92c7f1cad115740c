#!/usr/bin/env bash
# Process-level tests of `grantraj spectrum` and `grantraj integral-length`: the shipped
# LAMMPS dump through pipes, every number recomputed by an independent numpy
# implementation (deposition, FFT, shells, corrections, correlations), options, export,
# determinism, and bad input (exit codes, messages, nothing written).
# usage: test_spectrum.sh GRANTRAJ SOURCE_DIR
set -u
source "$(dirname "$0")/harness.sh"
PY=/usr/bin/python3
# pycheck DESC SCRIPT ARGS...: runs a numpy check; it prints one line per failure.
pycheck() {
  local desc=$1 script=$2
  shift 2
  local out
  if out=$("$PY" "$script" "$@" 2>&1); then ok; else bad "$desc: $out"; fi
}

DUMP_GZ=$SRC/datasets/lammps/sheared_box/dump.sheared.gz

# The reference: grains deposited with numpy (fractional coordinates of each frame's
# cell, NGP or CIC), numpy's rfftn, k from the reciprocal basis, shells round(|k|/dk),
# the window, aliasing and shot-noise corrections of spectrum.hpp, frame means.
cat >"$T/ref.py" <<'EOF'
import numpy as np

def grains(f, frames):
    pa = f["/particles/all"]
    dv = pa["fluctuation_velocity/value"] if "fluctuation_velocity" in pa else None
    assert dv is not None, "the reference needs a stored fluctuation_velocity"
    m = pa["mass"][()]
    for k in frames:
        yield pa["position/value"][k], dv[k], m, pa["box/edges/value"][k], pa["box/origin/value"][k]

def modes(x, dv, m, E, o, grid, scheme):
    grid = np.array(grid)
    s = (x - o) @ np.linalg.inv(E)  # x - o = s E (rows of E are the edges)
    u = grid * (s - np.floor(s))
    M, N = m.sum(), grid.prod()
    rho = np.zeros(grid)
    mom = np.zeros((3, *grid))
    if scheme == "ngp":
        corners = [(np.floor(u + 0.5).astype(int) % grid, np.ones(len(m)))]
    else:
        g0 = np.floor(u).astype(int)
        fr = u - g0
        corners = []
        for c in np.ndindex(2, 2, 2):
            c = np.array(c)
            w = np.prod(np.where(c == 1, fr, 1 - fr), axis=1)
            corners.append(((g0 + c) % grid, w))
    for g, w in corners:
        idx = tuple(g.T)
        np.add.at(rho, idx, m * w)
        for a in range(3):
            np.add.at(mom[a], idx, m * dv[:, a] * w)
    ugrid = mom * N / M
    uh = np.fft.rfftn(ugrid, axes=(1, 2, 3)) / N
    raw = np.abs(uh) ** 2
    ms = np.meshgrid(np.fft.fftfreq(grid[0], 1 / grid[0]), np.fft.fftfreq(grid[1], 1 / grid[1]),
                     np.arange(grid[2] // 2 + 1), indexing="ij")
    B = 2 * np.pi * np.linalg.inv(E)  # columns: reciprocal vectors
    k = sum(ms[a][..., None] * B[:, a] for a in range(3))
    mult = np.full(raw.shape[1:], 2.0)
    mult[:, :, 0] = 1
    if grid[2] % 2 == 0:
        mult[:, :, -1] = 1
    p = {"ngp": 1, "cic": 2}[scheme]
    W2 = np.ones(raw.shape[1:]); C = np.ones(raw.shape[1:])
    for a in range(3):
        w = 2 * np.pi * ms[a] / grid[a]
        W2 *= np.sinc(w / 2 / np.pi) ** (2 * p)
        sn = np.sin(w / 2) ** 2
        C *= 1 if scheme == "ngp" else 1 - 2 / 3 * sn
    S = (m[:, None] ** 2 * dv ** 2).sum(axis=0) / M ** 2
    return dict(raw=raw, k=k, mult=mult, W2=W2, C=C, S=S, mbar=M / len(m), empty=(rho == 0).mean(),
                energy_field=0.5 * M / len(m) * (ugrid ** 2).sum() / N)

def power(md, deconvolve, subtract):
    raw, S, C, W2 = md["raw"], md["S"][:, None, None, None], md["C"], md["W2"]
    if deconvolve:
        return (raw - S * C) / W2 + (0 if subtract else S)
    return raw - S * C if subtract else raw
EOF

cat >"$T/check_spectrum.py" <<'EOF'
import sys
import h5py
import numpy as np
sys.path.insert(0, sys.argv[1])
from ref import grains, modes, power

path, first, last, scheme, deconvolve, subtract = sys.argv[2], int(sys.argv[3]), int(sys.argv[4]), sys.argv[5], sys.argv[6] == "1", sys.argv[7] == "1"
f = h5py.File(path, "r")
ob = f["/analysis/spectrum"]
grid = ob["grid"][()]
last = min(last, f["/particles/all/position/value"].shape[0])
E0 = f["/particles/all/box/edges/value"][first]
dk = 2 * np.pi / max(E0[0, 0], E0[1, 1], E0[2, 2])
bad = []
K = len(ob["k"][()])
acc = np.zeros((4, K)); nm = np.zeros(K); ef = 0; empty = 0
frames = range(first, last)
for x, dv, m, E, o in grains(f, frames):
    md = modes(x, dv, m, E, o, grid, scheme)
    P = power(md, deconvolve, subtract)
    kk = np.linalg.norm(md["k"], axis=-1)
    sh = np.maximum(np.floor(kk / dk + 0.5 + 1e-9).astype(int), 1) - 1  # ties up, as spectrum.hpp
    sel = kk > 0
    if sh[sel].max() >= K:
        bad.append(f"a mode beyond the {K} shells written")
        break
    for a in range(3):
        acc[a] += np.bincount(sh[sel], (md["mult"] * 0.5 * md["mbar"] * P[a])[sel], K)
    acc[3] += np.bincount(sh[sel], (md["mult"] * 0.5 * md["mbar"] * md["raw"].sum(axis=0))[sel], K)
    nm += np.bincount(sh[sel], md["mult"][sel], K)
    ef += md["energy_field"]; empty += md["empty"]
F = len(frames)
Ec, Eraw = acc[:3] / (F * dk), acc[3] / (F * dk)
def close(name, got, want, tol):
    got, want = np.asarray(got, float), np.asarray(want, float)
    err = np.max(np.abs(got - want)) / np.max(np.abs(want))
    if not err <= tol:
        bad.append(f"{name}: relative difference {err:.3g} > {tol:g}\n  got  {got}\n  want {want}")
close("delta_k", ob["delta_k"][()], dk, 1e-14)
close("k", ob["k"][()], dk * np.arange(1, K + 1), 1e-14)
close("n_modes", ob["n_modes"][()], nm / F, 1e-14)
close("E_component", ob["E_component"][()], Ec, 1e-9)
close("E", ob["E"][()], Ec.sum(axis=0), 1e-9)
close("E_raw", ob["E_raw"][()], Eraw, 1e-9)
close("energy_field", ob["energy_field"][()], ef / F, 1e-12)
close("empty_cell_fraction", ob["empty_cell_fraction"][()], empty / F, 1e-12)
# Parseval on the grid: the shells hold all modes but k = 0.
close("Parseval", ob["energy_raw"][()] + ob["energy_mean"][()], ob["energy_field"][()], 1e-10)
close("E_normalised", ob["E_normalised"][()], ob["E"][()] / ob["E"][0], 1e-14)
d = f["/particles/all/diameter"][()].mean()
# The rule of trusted_shells: shell centres n dk up to pi/d, to a relative 1e-9.
n_trusted = int(np.floor(np.pi / d / ob["delta_k"][()] * (1 + 1e-9)))
if not np.array_equal(ob["trusted"][()], (np.arange(1, K + 1) <= n_trusted).astype(int)) or abs(ob["k_trusted"][()] - np.pi / d) > 1e-14:
    bad.append("trusted flags are not n dk <= pi/d (1 + 1e-9)")
for name in ("k", "E", "E_error", "E_component", "E_normalised", "E_raw", "shot_noise", "k_trusted", "delta_k", "energy_field"):
    if "unit" not in ob[name].attrs:
        bad.append(f"{name} has no unit")
if ob["E"].attrs["unit"] != "m*(d/tau)^2*d" or ob["k"].attrs["unit"] != "1/d":
    bad.append(f"units: E {ob['E'].attrs['unit']}, k {ob['k'].attrs['unit']}")
for b in bad:
    print(b)
sys.exit(1 if bad else 0)
EOF

cat >"$T/check_length.py" <<'EOF'
import sys
import h5py
import numpy as np
sys.path.insert(0, sys.argv[1])
from ref import grains, modes, power

path, first, last = sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
f = h5py.File(path, "r")
last = min(last, f["/particles/all/position/value"].shape[0])
ob = f["/analysis/integral_length"]
grid = ob["grid"][()]
r = ob["r"][()]
bad = []
lines = np.zeros((3, 3, len(r))); num = den = 0
frames = range(first, last)
for x, dv, m, E, o in grains(f, frames):
    md = modes(x, dv, m, E, o, grid, "cic")
    P = power(md, False, False) * md["mult"]  # the default: coarse-grained, self term kept
    P[:, 0, 0, 0] = 0
    kk = np.linalg.norm(md["k"], axis=-1)
    for d in range(3):
        ph = np.cos(r[:, None, None, None] * md["k"][None, ..., d])
        for a in range(3):
            lines[d, a] += (P[a][None] * ph).reshape(len(r), -1).sum(axis=1)
    sel = kk > 0
    num += (P.sum(axis=0)[sel] / kk[sel]).sum(); den += P.sum()
lines /= len(frames)
def first_zero(R, dr):
    R = R / R[0]; s = 0
    for j in range(1, len(R)):
        a, b = R[j - 1], R[j]
        if b <= 0:
            return s + 0.5 * a * (a / (a - b)) * dr
        s += 0.5 * (a + b) * dr
    return s
got = ob["correlation"][()]  # [R][dir][comp]
err = np.nanmax(np.abs(got.transpose(1, 2, 0) - lines)) / np.abs(lines).max()
if not err < 1e-9:
    bad.append(f"correlation differs from numpy by {err:.3g}")
L = np.array([[first_zero(lines[d, a], r[1]) for a in range(3)] for d in range(3)])
if not np.allclose(ob["length"][()], L, rtol=1e-9):
    bad.append(f"length {ob['length'][()]} vs numpy {L}")
if not abs(ob["isotropic"][()] - 0.75 * np.pi * num / den) < 1e-9 * ob["isotropic"][()]:
    bad.append(f"isotropic {ob['isotropic'][()]} vs numpy {0.75 * np.pi * num / den}")
if not np.allclose(ob["longitudinal"][()], np.diag(ob["length"][()])):
    bad.append("longitudinal is not the diagonal of length")
for name in ("r", "correlation", "length", "length_error", "isotropic", "white_noise_length"):
    if "unit" not in ob[name].attrs:
        bad.append(f"{name} has no unit")
for b in bad:
    print(b)
sys.exit(1 if bad else 0)
EOF

# --- the command line ---
for tool in spectrum integral-length; do
  expect 0 'Example' "help $tool" -- "$G" help "$tool"
  expect 2 "grantraj $tool: .*--bogus" "$tool: unknown option" -- "$G" "$tool" --bogus
  expect 2 "grantraj $tool: .*--grid wants N or N1,N2,N3" "$tool: --grid 0" -- "$G" "$tool" --grid 0
  expect 2 "grantraj $tool: .*--grid wants N or N1,N2,N3" "$tool: --grid 8,8" -- "$G" "$tool" --grid 8,8
  expect 2 "grantraj $tool: .*--assignment" "$tool: bad --assignment" -- "$G" "$tool" --assignment pcs
  expect 2 "grantraj $tool: .*--blocks" "$tool: --blocks 1" -- "$G" "$tool" --blocks 1
done
expect 0 'grantraj import-lammps dump.gz \| grantraj unshear \| grantraj spectrum -o s.h5' "help shows the pipeline" -- \
  "$G" spectrum --help
expect 0 'pi/d' "help states the trusted range" -- "$G" spectrum --help

# --- the shipped dump through pipes ---
"$G" import-lammps -q "$DUMP_GZ" -o "$T/run.h5"
"$G" unshear -q "$T/run.h5" -o "$T/u.h5"
if "$G" import-lammps -q "$DUMP_GZ" | "$G" unshear | "$G" spectrum -o "$T/s.h5" 2>"$T/err"; then ok; else bad "import | unshear | spectrum: $(cat "$T/err")"; fi
pycheck "numpy cross-check of the default spectrum (CIC, deconvolved, shot noise removed)" "$T/check_spectrum.py" "$T" "$T/s.h5" 0 1000 cic 1 1
expect 0 '' "spectrum --assignment ngp --no-deconvolve --keep-shot-noise" -- \
  "$G" spectrum "$T/u.h5" --assignment ngp --no-deconvolve --keep-shot-noise --frames 10:30 --grid 12,14,16 -o "$T/s_ngp.h5"
pycheck "numpy cross-check, raw NGP spectrum on 12x14x16, frames 10:30" "$T/check_spectrum.py" "$T" "$T/s_ngp.h5" 10 30 ngp 0 0
expect 0 '' "spectrum --keep-shot-noise --every 5" -- "$G" spectrum "$T/u.h5" --keep-shot-noise --frames 0:50 --every 5 -o "$T/s_keep.h5"
n=$("$G" export "$T/s_keep.h5" spectrum/n_frames | tail -n 1)
if [[ $n == 10 ]]; then ok; else bad "--frames 0:50 --every 5 uses 10 frames, not $n"; fi
out=$("$G" show "$T/s.h5")
if grep -q '/analysis/spectrum/E  *\[14\] \[m\*(d/tau)^2\*d\]' <<<"$out" && grep -q 'trajectory: 362 particles, 101 frames' <<<"$out"; then
  ok
else
  bad "show: trajectory carried, E with its unit: $out"
fi
out=$("$G" export "$T/s.h5" spectrum/E_normalised)
if [[ $(sed -n 2p <<<"$out") == 'E_normalised[1]' && $(sed -n 3p <<<"$out") == 1 && $(wc -l <<<"$out") -eq 16 ]]; then ok; else bad "export spectrum/E_normalised: $(head -4 <<<"$out")"; fi

# Without `unshear` dv is computed as unshear does: the same numbers.
"$G" import-lammps -q "$DUMP_GZ" | "$G" spectrum -o "$T/s_direct.h5"
same=$("$PY" -c "
import h5py, numpy as np, sys
a, b = (h5py.File(p, 'r')['/analysis/spectrum'] for p in sys.argv[1:])
print(int(np.array_equal(a['E'][()], b['E'][()])), b.attrs['source'])" "$T/s.h5" "$T/s_direct.h5")
if [[ $same == "1 velocity and position"* ]]; then ok; else bad "spectrum without unshear: $same"; fi
# The corrected spectrum is a property of the grains, not of the grid: on the trusted
# shells 1 and 2, grids of 10^3 and 21^3 nodes and the CIC and TSC kernels agree to 2%
# (measured: 0.08% and 0.14%); the raw spectra differ by 7% and 22%, so wrong window or shot-noise
# corrections would show. (Same frames, so the noise is shared: the differences are the
# corrections' alone.)
"$G" spectrum "$T/u.h5" --grid 10 -o "$T/g10.h5"
"$G" spectrum "$T/u.h5" --grid 21 --assignment tsc -o "$T/g21.h5"
gridcheck=$("$PY" -c "
import h5py, numpy as np, sys
a, b = (h5py.File(p, 'r')['/analysis/spectrum'] for p in sys.argv[1:])
E = np.abs(a['E'][:2] - b['E'][:2]) / np.abs(a['E'][:2])
R = np.abs(a['E_raw'][:2] - b['E_raw'][:2]) / np.abs(a['E_raw'][:2])
print('ok' if E.max() < 0.02 and R.max() > 0.05 else f'E differs by {E}, E_raw by {R}')" "$T/g10.h5" "$T/g21.h5")
if [[ $gridcheck == ok ]]; then ok; else bad "the corrected spectrum depends on the grid: $gridcheck"; fi
# The same command gives the same bytes.
"$G" spectrum "$T/u.h5" -o "$T/s1.h5"
mv "$T/s1.h5" "$T/s2.h5"
"$G" spectrum "$T/u.h5" -o "$T/s1.h5"
if cmp -s "$T/s1.h5" "$T/s2.h5"; then ok; else bad "spectrum is not deterministic"; fi

# integral-length: the default (coarse-grained at d, CIC) against numpy.
if "$G" import-lammps -q "$DUMP_GZ" | "$G" unshear | "$G" integral-length -o "$T/l.h5" 2>"$T/err"; then ok; else bad "import | unshear | integral-length: $(cat "$T/err")"; fi
pycheck "numpy cross-check of the correlations and lengths" "$T/check_length.py" "$T" "$T/l.h5" 0 1000
# Uncorrelated grains would give 0.75 h along x with CIC (h = d here), less about 1%
# on this 7^3 grid for the k = 0 mode left out: the floor is written.
wn=$("$G" export "$T/l.h5" integral_length/white_noise_length | sed -n 3p | cut -f1)
if awk -v v="$wn" 'BEGIN {exit !(v > 0.72 && v < 0.76)}'; then ok; else bad "white_noise_length_xx = $wn, not 0.75"; fi

# integral-length --pairs: no grid; the pair sums against numpy's O(N^2) minimum images.
cat >"$T/check_pairs.py" <<'EOF'
import sys
import h5py
import numpy as np

path, first, last = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
f = h5py.File(path, "r")
ob = f["/analysis/pair_correlation"]
pa = f["/particles/all"]
dr, r_max = ob["dr"][()], ob["r_max"][()]
r_bins = ob["r"][()]
R = len(r_bins)
bad = []
cnt, tot, lon = np.zeros(R), np.zeros(R), np.zeros(R)
dv2 = grains = 0
offsets = np.array(np.meshgrid([-1, 0, 1], [-1, 0, 1], [-1, 0, 1], indexing="ij")).reshape(3, -1).T
for k in range(first, last):
    x, dv, E = pa["position/value"][k], pa["fluctuation_velocity/value"][k], pa["box/edges/value"][k]
    s = (x[None, :, :] - x[:, None, :]) @ np.linalg.inv(E)  # r_ij = x_j - x_i = s E
    s -= np.round(s)
    cand = (s[:, :, None, :] + offsets[None, None]) @ E  # [N][N][27][3]: the shortest is among them
    best = np.argmin((cand ** 2).sum(-1), axis=2)
    r = np.take_along_axis(cand, best[:, :, None, None], axis=2)[:, :, 0]
    d = np.linalg.norm(r, axis=-1)
    i, j = np.nonzero((d < r_max) & ~np.eye(len(x), dtype=bool))
    b = np.minimum((d[i, j] / dr).astype(int), R - 1)
    u = r[i, j] / d[i, j][:, None]
    cnt += np.bincount(b, minlength=R)
    tot += np.bincount(b, (dv[i] * dv[j]).sum(-1), R)
    lon += np.bincount(b, (dv[i] * u).sum(-1) * (dv[j] * u).sum(-1), R)
    dv2 += (dv ** 2).sum()
    grains += len(x)
var = dv2 / grains
with np.errstate(invalid="ignore", divide="ignore"):
    want = {"": tot / cnt / var, "_longitudinal": lon / cnt / (var / 3),
            "_transverse": (tot - lon) / 2 / cnt / (var / 3)}

def close(name, got, want, tol=1e-9):
    got, want = np.atleast_1d(np.asarray(got, float)), np.atleast_1d(np.asarray(want, float))
    if not np.array_equal(np.isnan(got), np.isnan(want)):
        bad.append(f"{name}: NaN in different bins")
        return
    m = ~np.isnan(want)
    err = np.max(np.abs(got[m] - want[m])) / max(np.max(np.abs(want[m])), 1e-300)
    if not err <= tol:
        bad.append(f"{name}: relative difference {err:.3g}")

def length(w):
    # The line through (0, 1) and the populated bins (under 1 % of the fullest bin's pairs
    # count as empty), trapezoids to its first zero.
    keep = ~np.isnan(w) & (cnt >= 0.01 * cnt.max())
    rs = np.concatenate([[0], r_bins[keep]])
    fs = np.concatenate([[1], w[keep]])
    neg = np.nonzero(fs <= 0)[0]
    if len(neg) == 0:
        return np.trapz(fs, rs)
    n = neg[0]
    return np.trapz(fs[:n], rs[:n]) + 0.5 * fs[n - 1] ** 2 / (fs[n - 1] - fs[n]) * (rs[n] - rs[n - 1])

close("pairs", ob["pairs"][()], cnt / (last - first), 1e-14)
close("variance", ob["variance"][()], var, 1e-12)
for part, w in want.items():
    close("f" + part, ob["f" + part][()], w)
    close("length" + part, ob["length" + part][()], length(w))
for name in ("r", "pairs", "f", "f_error", "length", "length_error", "crossing", "variance", "mean_diameter"):
    if "unit" not in ob[name].attrs:
        bad.append(f"{name} has no unit")
if "integral_length" in f["/analysis"]:
    bad.append("--pairs also wrote /analysis/integral_length")
for b in bad:
    print(b)
sys.exit(1 if bad else 0)
EOF
if "$G" integral-length --pairs "$T/u.h5" --frames 0:10 -o "$T/lp.h5" 2>"$T/err"; then ok; else bad "integral-length --pairs: $(cat "$T/err")"; fi
pycheck "numpy cross-check of the pair correlation (frames 0:10)" "$T/check_pairs.py" "$T/lp.h5" 0 10
if "$G" import-lammps -q "$DUMP_GZ" | "$G" unshear | "$G" integral-length --pairs -o "$T/lp_all.h5" 2>"$T/err"; then
  ok
else
  bad "import | unshear | integral-length --pairs: $(cat "$T/err")"
fi
lp=$("$PY" -c "
import h5py, sys
g = h5py.File(sys.argv[1], 'r')['/analysis/pair_correlation']
L, d = g['length'][()], g['mean_diameter'][()]
print('ok' if 0.3 * d < L < 5 * d else f'length {L} is not within 0.3-5 d (d = {d})')" "$T/lp_all.h5")
if [[ $lp == ok ]]; then ok; else bad "integral-length --pairs on the demo: $lp"; fi
expect 2 'grantraj integral-length: .*--r-max.*--pairs' "--r-max without --pairs" -- \
  "$G" integral-length "$T/u.h5" --r-max 1 -o "$T/o6.h5"
no_output "$T/o6.h5" "--r-max without --pairs"
expect 2 'grantraj integral-length: .*--dr.*--pairs' "--dr without --pairs" -- "$G" integral-length "$T/u.h5" --dr 0.1 -o "$T/o6.h5"
expect 2 'grantraj integral-length: .*--grid' "--pairs with --grid" -- "$G" integral-length "$T/u.h5" --pairs --grid 8 -o "$T/o6.h5"
no_output "$T/o6.h5" "--pairs with --grid"

# --- what the demo shows (printed for the record; docs/physics.md k: peak, then decay; 1-2 d) ---
"$PY" - "$T/s.h5" "$T/s_keep.h5" "$T/l.h5" <<'EOF'
import sys, h5py, numpy as np
s, k2, l = (h5py.File(p, "r")["/observables"] for p in sys.argv[1:])
sp, kp = s["spectrum"], k2["spectrum"]
print("demo spectrum (k <= pi/d trusted):")
for i, k in enumerate(sp["k"][()]):
    print(f"  k = {k:6.3f}{'*' if sp['trusted'][i] else ' '}  E/E1 = {sp['E_normalised'][i]:8.4f} +- {sp['E_normalised_error'][i]:.4f}"
          f"   with shot noise kept: {kp['E_normalised'][i]:8.4f}")
il = l["integral_length"]
print("demo integral lengths [d] (rows x, y, z direction; columns component):")
for d in range(3):
    print("  " + "  ".join(f"{il['length'][d, a]:.3f} +- {il['length_error'][d, a]:.3f}" for a in range(3)))
print(f"  isotropic {il['isotropic'][()]:.3f} +- {il['isotropic_error'][()]:.3f}; white-noise floor {il['white_noise_length'][0, 0]:.3f}")
EOF

# --- bad input: exit 1 with a message, nothing written ---
zcat "$DUMP_GZ" | head -n $((375 + 2 * 373)) |
  awk '/^ITEM: ATOMS/ {print "ITEM: ATOMS id type x y z ix iy iz"; atoms = 1; next}
       /^ITEM:/ {atoms = 0} atoms {print $1, $2, $3, $4, $5, $6, $7, $8; next} {print}' >"$T/novel.dump"
"$G" import-lammps -q "$T/novel.dump" -o "$T/novel.h5"
for tool in spectrum integral-length; do
  expect 1 "grantraj $tool: the trajectory has no velocities.*novel.h5" "$tool: trajectory without velocities" -- \
    "$G" "$tool" "$T/novel.h5" -o "$T/o1.h5"
  no_output "$T/o1.h5" "$tool: trajectory without velocities"
  expect 1 'the trajectory has no velocities.*stdin' "$tool: no velocities, through a pipe" -- \
    bash -c "'$G' import-lammps -q '$T/novel.dump' | '$G' $tool -o '$T/o2.h5'"
  no_output "$T/o2.h5" "$tool: no velocities, pipe"
  expect 1 "grantraj $tool: the grid 100000x100000x100000 needs about .* GiB, more than the .* GiB of memory available" \
    "$tool: a grid larger than memory" -- "$G" "$tool" "$T/u.h5" --grid 100000 -o "$T/o3.h5"
  no_output "$T/o3.h5" "$tool: huge grid"
  expect 1 'no frames left to analyse' "$tool: --frames past the end" -- "$G" "$tool" "$T/u.h5" --frames 200: -o "$T/o4.h5"
  no_output "$T/o4.h5" "$tool: --frames past the end"
done
printf 'ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n0\nITEM: BOX BOUNDS pp pp pp\n0 7\n0 7\n0 7\nITEM: ATOMS id type x y z vx vy vz\n' >"$T/zero.dump"
"$G" import-lammps -q --dt 0.02 "$T/zero.dump" -o "$T/zero.h5"
for tool in spectrum integral-length; do
  expect 1 "grantraj $tool: the trajectory has no particles.*zero.h5" "$tool: zero particles" -- \
    "$G" "$tool" "$T/zero.h5" -o "$T/o5.h5"
  no_output "$T/o5.h5" "$tool: zero particles"
done
finish
