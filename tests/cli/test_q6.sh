#!/usr/bin/env bash
# Process-level tests of `grantraj q6`: the shipped dense sheared LAMMPS state shows no
# crystalline order, every number of three frames (one on a flip) recomputed by brute
# force with numpy/scipy, a tilted fcc dump gives 0.5745 through the whole pipe, the
# options, determinism across thread counts, and bad input.
# usage: test_q6.sh GRANTRAJ SOURCE_DIR
set -u
source "$(dirname "$0")/harness.sh"
PY=/usr/bin/python3
# pycheck DESC SCRIPT ARGS...: runs a python check; it prints one line per failure.
pycheck() {
  local desc=$1
  shift
  local out
  if out=$("$PY" "$@" 2>&1); then ok; else bad "$desc: $out"; fi
}
DUMP_GZ=$SRC/datasets/lammps/sheared_box/dump.sheared.gz

# --- the command line ---
expect 0 'fcc 0.5745' "help q6 gives the reference values" -- "$G" help q6
expect 0 'NOT a crystallinity' "help says what a disordered state gives" -- "$G" q6 --help
expect 0 'grantraj import-lammps dump.gz \| grantraj q6 \| grantraj export - q6' "help shows the pipeline" -- "$G" q6 --help
expect 2 'grantraj q6: .*--bogus' "unknown option" -- "$G" q6 --bogus
expect 2 'grantraj q6: .*--neighbours' "--neighbours 0" -- "$G" q6 --neighbours 0
expect 2 'grantraj q6: .*--cutoff' "negative --cutoff" -- "$G" q6 --cutoff -1
expect 2 'excludes' "--neighbours with --cutoff" -- "$G" q6 --neighbours 12 --cutoff 1.2
expect 2 'grantraj q6: .*--l' "--l 0" -- "$G" q6 --l 0
expect 2 'grantraj q6: .*--every' "--every 0" -- "$G" q6 --every 0

# --- the shipped dump (362 grains, phi 0.55, sheared to strain 7) through a pipe ---
"$G" import-lammps -q "$DUMP_GZ" -o "$T/run.h5"
if "$G" import-lammps -q "$DUMP_GZ" | "$G" q6 --per-particle -o "$T/q.h5" 2>"$T/err"; then ok; else bad "import | q6: $(cat "$T/err")"; fi

# No crystalline order. Bounds: an ideal gas gives Q6 = 1.3/sqrt(N N_b) = 0.020 (unit
# tests), a dense disordered packing a few times that because neighbouring particles
# share neighbours (here 0.025-0.060, 1.7-4.0 x 1/sqrt(N N_b)); fcc gives 0.5745 and a
# crystallite of one orientation holding a fraction X of the grains adds ~0.57 X. So
# Q6 < 0.1 in every frame (6.6/sqrt(12 N), < fcc/5: under ~17 % crystal) and < 0.06 on
# average; and the local q6 stays in the disordered range 0.29-0.42, well below fcc.
cat >"$T/disorder.py" <<'EOF'
import sys
import h5py
import numpy as np
f = h5py.File(sys.argv[1], "r")
g = f["/analysis/q6"]
Q, s, qm = g["Q6"][()], g["Q6_random_scale"][()], g["q6_mean"][()]
bad = []
n = f["/particles/all/id"].shape[0]
if len(Q) != 101: bad.append(f"{len(Q)} frames, not 101")
if not np.allclose(s, 1 / np.sqrt(n * 12), rtol=1e-14): bad.append(f"Q6_random_scale {s[0]} vs 1/sqrt(12 N)")
# The baseline over the frame's lists: sqrt(1 + f) times the scale, f in (0, 1] the mutual bonds;
# a dense packing's 12 nearest are mostly mutual (f ~ 0.7-0.9).
r = g["Q6_random"][()] / s
if not (np.all(r > 1.2) and np.all(r < np.sqrt(2) + 1e-12)): bad.append(f"Q6_random/scale {r.min()}..{r.max()} outside 1.2-sqrt2")
if not Q.max() < 0.1: bad.append(f"max Q6 {Q.max()} >= 0.1: crystalline order?")
if not Q.mean() < 0.06: bad.append(f"mean Q6 {Q.mean()} >= 0.06")
if not Q.min() > 1 / np.sqrt(12 * n): bad.append(f"min Q6 {Q.min()} below 1/sqrt(N N_b), less than a gas?")
if not (0.29 < qm.min() and qm.max() < 0.42): bad.append(f"q6_mean {qm.min()}..{qm.max()} outside 0.29-0.42")
for name in ("Q6", "q6_mean", "q6_std", "Q6_random_scale", "Q6_random", "n_bonds_mean", "frame", "step", "strain"):
    if g[name].attrs["unit"] != "1": bad.append(f"{name} unit {g[name].attrs['unit']}")
if g["time"].attrs["unit"] != "tau": bad.append("time unit")
if not np.array_equal(g["step"][()], f["/particles/all/position/step"][()]): bad.append("step")
if not np.array_equal(g["strain"][()], f["/particles/all/lees_edwards/strain/value"][()]): bad.append("strain")
if not np.all(g["n_bonds_mean"][()] == 12) or np.any(g["n_isolated"][()] != 0): bad.append("bonds")
if g.attrs["l"] != 6 or g.attrs["neighbours"] != 12 or g.attrs["cutoff"] != 0 or g.attrs["n_particles"] != n: bad.append("attributes")
p = g["per_particle/value"][()]
if p.shape != (101, n): bad.append(f"per_particle shape {p.shape}")
if not np.allclose(p.mean(axis=1), qm, rtol=1e-12): bad.append("per-particle mean != q6_mean")
if not np.allclose(p.std(axis=1, ddof=1), g["q6_std"][()], rtol=1e-10): bad.append("q6_std")
print(f"sheared LAMMPS state: Q6 {Q.min():.4f}..{Q.max():.4f} (mean {Q.mean():.4f}), "
      f"{Q.min()/s[0]:.2f}..{Q.max()/s[0]:.2f} x 1/sqrt(N N_b) = {s[0]:.4f}; q6_mean {qm.min():.3f}..{qm.max():.3f}", file=sys.stderr)
for b in bad: print(b)
sys.exit(1 if bad else 0)
EOF
if out=$("$PY" "$T/disorder.py" "$T/q.h5" 2>"$T/summary"); then ok; else bad "no crystalline order: $out"; fi
cat "$T/summary"

# Brute force with numpy and scipy.special.sph_harm for frames 0, 10 (xz = 3.5000000000000004,
# a flip frame) and 11 (just flipped, xz = -3.15): every image in {-1,0,1}^3 of the
# fractional minimum image, the 12 nearest, q_lm, q6 and Q6.
cat >"$T/brute.py" <<'EOF'
import sys
import h5py
import numpy as np
try:
    from scipy.special import sph_harm
except ImportError:
    print("scipy missing: brute-force cross-check skipped", file=sys.stderr)
    sys.exit(0)
f = h5py.File(sys.argv[1], "r")
g, pa = f["/analysis/q6"], f["/particles/all"]
bad = []
shifts = np.array([(a, b, c) for a in (-1, 0, 1) for b in (-1, 0, 1) for c in (-1, 0, 1)], float)
for k in (0, 10, 11):
    x, E = pa["position/value"][k], pa["box/edges/value"][k]
    s = x @ np.linalg.inv(E)
    bonds = []
    for i in range(len(x)):
        ds = s - s[i]
        ds -= np.round(ds)
        d = (ds[:, None, :] + shifts[None]) @ E  # [N][27][3]
        r2 = (d ** 2).sum(axis=2)
        r2[i, 13] = np.inf  # itself
        bonds.append(d.reshape(-1, 3)[np.argsort(r2.ravel())[:12]])
    b = np.array(bonds)  # [N][12][3]
    th = np.arccos(b[..., 2] / np.linalg.norm(b, axis=2))
    ph = np.arctan2(b[..., 1], b[..., 0])
    qlm = np.array([sph_harm(m, 6, ph, th).mean(axis=1) for m in range(-6, 7)])  # [13][N]
    q = np.sqrt(4 * np.pi / 13 * (abs(qlm) ** 2).sum(axis=0))
    Qb = np.sqrt(4 * np.pi / 13 * (abs(qlm.mean(axis=1)) ** 2).sum())
    got = g["per_particle/value"][k]
    if np.max(abs(got - q)) > 1e-10: bad.append(f"frame {k}: per-particle q6 differs by {np.max(abs(got - q))}")
    if abs(g["Q6"][k] - Qb) > 1e-10: bad.append(f"frame {k}: Q6 {g['Q6'][k]} vs numpy {Qb}")
    print(f"frame {k} (xz {E[2,0]!r}): Q6 {g['Q6'][k]:.6f}, numpy {Qb:.6f}", file=sys.stderr)
for b in bad: print(b)
sys.exit(1 if bad else 0)
EOF
pycheck "numpy brute-force cross-check" "$T/brute.py" "$T/q.h5"

# --- a perfect fcc crystal in a tilted cell, through import-lammps | q6 ---
# 4x4x4 cubic cells of a = 1.5 (256 atoms), xy = a, and xz = 2a = Lx/2 then xz = -Lx/2
# (the flipped cell): both map the lattice onto itself, so Q6 = q6 = 0.5745 (freud 0.57452416).
"$PY" - "$T/fcc.dump" <<'EOF'
import sys
import numpy as np
a, n = 1.5, 4
L = a * n
basis = np.array([[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]])
pts = np.array([(np.array([i, j, k]) + b) * a for i in range(n) for j in range(n) for k in range(n) for b in basis])
with open(sys.argv[1], "w") as out:
    for step, xz in ((0, L / 2), (100, -L / 2)):
        xy, yz = a, 0.0
        E = np.array([[L, 0, 0], [xy, L, 0], [xz, yz, L]])
        s = pts @ np.linalg.inv(E)
        s -= np.floor(s)
        x = s @ E
        lo = min(0, xy, xz, xy + xz); hi = max(0, xy, xz, xy + xz)
        out.write(f"ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ATOMS\n{len(x)}\n")
        out.write(f"ITEM: BOX BOUNDS xy xz yz pp pp pp\n{lo:.17g} {L + hi:.17g} {xy:.17g}\n"
                  f"0 {L:.17g} {xz:.17g}\n0 {L:.17g} {yz:.17g}\nITEM: ATOMS id type x y z ix iy iz\n")
        for i, p in enumerate(x):
            out.write(f"{i + 1} 1 {p[0]:.17g} {p[1]:.17g} {p[2]:.17g} 0 0 0\n")
EOF
# columns: Q6 Q6_random Q6_random_scale frame n_bonds_mean n_isolated q6_mean ...
out=$("$G" import-lammps -q --dt 0.01 "$T/fcc.dump" | "$G" q6 | "$G" export - q6)
if awk -F'\t' 'NR > 2 {n++; d = $1 - 0.57452426; if (d < -1e-9 || d > 1e-9) bad = 1; d = $7 - 0.57452426; if (d < -1e-9 || d > 1e-9) bad = 1}
     END {exit !(n == 2 && !bad)}' <<<"$out"; then ok; else bad "fcc in a tilted cell: Q6, q6_mean should be 0.5745: $out"; fi

# --- options ---
expect 0 '' "--frames --every" -- "$G" q6 "$T/run.h5" --frames 5:60 --every 10 -o "$T/q2.h5"
fr=$("$G" export "$T/q2.h5" q6/frame | tail -n +3 | tr '\n' ' ')
if [[ $fr == "5 15 25 35 45 55 " ]]; then ok; else bad "--frames 5:60 --every 10 gives frames: $fr"; fi
expect 0 '' "--cutoff" -- "$G" q6 "$T/run.h5" --cutoff 1.3 -o "$T/q3.h5"
pycheck "--cutoff attributes and bond counts" - "$T/q3.h5" <<'EOF'
import sys, h5py
g = h5py.File(sys.argv[1], "r")["/analysis/q6"]
nb = g["n_bonds_mean"][()]
bad = []
if g.attrs["cutoff"] != 1.3 or g.attrs["neighbours"] != 0: bad.append("attributes")
if not (4 < nb.min() and nb.max() < 12): bad.append(f"bonds within 1.3 d: {nb.min()}..{nb.max()}")
if not g["Q6"][()].max() < 0.1: bad.append("Q6 with a cutoff")
for b in bad: print(b)
sys.exit(1 if bad else 0)
EOF
expect 0 '' "--l 4" -- "$G" q6 "$T/run.h5" --l 4 --frames :3 -o "$T/q4.h5"
if "$G" export "$T/q4.h5" q4 | sed -n 2p | grep -q '^Q4\[1\].*q4_mean'; then ok; else bad "--l 4 writes /observables/q4/{Q4, q4_mean}"; fi
out=$("$G" export "$T/q.h5" q6/per_particle --frame 3)
if [[ $(wc -l <<<"$out") -eq 364 ]] && sed -n 2p <<<"$out" | grep -q $'^id\tper_particle\\[1\\]'; then ok; else bad "export q6/per_particle --frame 3: $(head -3 <<<"$out")"; fi
out=$("$G" show "$T/q.h5")
if grep -q '/analysis/q6/Q6  *\[101\] \[1\]' <<<"$out" && grep -q '/analysis/q6/per_particle/value  *\[101\]\[362\] \[1\]' <<<"$out" &&
  grep -q 'grantraj q6' <<<"$out"; then ok; else bad "show lists q6 and its provenance: $out"; fi
# Running q6 on its own output replaces /analysis/q6.
expect 0 '' "q6 of a q6 output" -- "$G" q6 "$T/q.h5" --frames :2 -o "$T/q5.h5"
if [[ $("$G" export "$T/q5.h5" q6/Q6 | wc -l) -eq 4 ]]; then ok; else bad "q6 replaces its observables"; fi

# Determinism: the same bytes with 1 and 2 threads (sums run in row order).
"$G" q6 "$T/run.h5" --threads 1 --no-provenance --per-particle -o "$T/t1.h5"
"$G" q6 "$T/run.h5" --threads 2 --no-provenance --per-particle -o "$T/t2.h5"
if cmp -s "$T/t1.h5" "$T/t2.h5"; then ok; else bad "--threads 1 and 2 give different bytes"; fi

# --- bad input: exit 1 with a message naming the file, nothing written ---
printf 'ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n0\nITEM: BOX BOUNDS pp pp pp\n0 5\n0 5\n0 5\nITEM: ATOMS id type x y z\n' >"$T/zero.dump"
"$G" import-lammps -q "$T/zero.dump" -o "$T/zero.h5"
expect 1 'grantraj q6: the trajectory has no particles.*zero.h5' "zero particles" -- "$G" q6 "$T/zero.h5" -o "$T/o1.h5"
no_output "$T/o1.h5" "zero particles"
{
  printf 'ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n5\nITEM: BOX BOUNDS pp pp pp\n0 5\n0 5\n0 5\nITEM: ATOMS id type x y z\n'
  printf '1 1 1 1 1\n2 1 2 1 1\n3 1 1 2 1\n4 1 1 1 2\n5 1 1 1 1\n'
} >"$T/five.dump"
"$G" import-lammps -q "$T/five.dump" -o "$T/five.h5"
expect 1 'needs at least 13 particles, the trajectory has 5.*five.h5' "fewer particles than neighbours" -- \
  "$G" q6 "$T/five.h5" -o "$T/o2.h5"
no_output "$T/o2.h5" "fewer particles than neighbours"
expect 1 'needs at least 13 particles.*stdin' "fewer particles, through a pipe" -- \
  bash -c "'$G' import-lammps -q '$T/five.dump' | '$G' q6 -o '$T/o3.h5'"
expect 1 'particles id 1 and id 5 are at the same position.*five.h5: frame 0 \(step 0\)' "coincident particles" -- \
  "$G" q6 "$T/five.h5" --neighbours 3 -o "$T/o4.h5"
no_output "$T/o4.h5" "coincident particles"
expect 1 'no frames left to analyse' "--frames past the end" -- "$G" q6 "$T/run.h5" --frames 200: -o "$T/o5.h5"
no_output "$T/o5.h5" "--frames past the end"
expect 2 '--frames: frame range wants A:B' "malformed --frames" -- "$G" q6 "$T/run.h5" --frames 3-7 -o "$T/o6.h5"
expect 1 'not an HDF5' "a text file" -- "$G" q6 "$T/five.dump" -o "$T/o7.h5"
no_output "$T/o7.h5" "a text file"
finish
