#!/usr/bin/env bash
# generate --initial and lammps-deck --initial: a state read from a grantraj document, a
# LAMMPS dump (export-lammps) or a LAMMPS data file (lammps-deck) starts the same run as
# the state it came from; a tilted state keeps its tilt and flips where the plan says;
# bad files and boxes are refused with the file named.
# usage: test_initial.sh GRANTRAJ SOURCE_DIR
set -u
source "$(dirname "$0")/harness.sh"
cd "$T" || exit 1
PY=/usr/bin/python3
# 225 grains at rate 0.01, dt 0.02: 1250 steps (26 frames, every 50) to tilt 1.5 of 6;
# runs from a state go 500 steps (strain 0.1).
# Frictionless: no file carries the tangential springs, so a run restarted with friction
# differs from its continuation by the reset springs (1e-2 d in 100 steps here).
S=(--set run.prep_strain=0 --set run.prod_strain=0.1 --set run.snapshot_every=50 --set run.checkpoint_every=0
  --set contact.mu=0)
SC=$SRC/tests/data/scene_generate.toml
"$G" generate -q "$SC" "${S[@]}" --set run.prod_strain=0.25 -o a.h5 || { bad "generate"; finish; exit; }

# same_run X Y DESC: the last frames' positions and velocities of two runs agree to TOL.
same_run() {
  $PY - "$1" "$2" "$4" <<'PYEOF' && ok || bad "$3"
import sys, h5py, numpy as np
a, b = (h5py.File(p, "r") for p in sys.argv[1:3])
tol = float(sys.argv[3])
for name in ("position", "velocity"):
    x, y = a[f"particles/all/{name}/value"][-1], b[f"particles/all/{name}/value"][-1]
    d = np.abs(x - y).max()
    assert x.shape == y.shape and d <= tol, f"{name}: max difference {d} > {tol}"
PYEOF
}
# 1. Frame 3 of a document (step 150): b's first frame is that state (to the bit but for
# positions, which the setup's wrap maps through fractional coordinates: an ulp of 6 d,
# 9e-16), tilt included. 100 steps on, b is a's frame 5 but for the setup: its forces see the current
# tilt where a's step 151 used step 150's forces, which saw the tilt of step 149 (LAMMPS's
# one-step lag, docs/physics.md), a kick of ~1e-5 d/tau to pairs across z. Measured 1e-5 d
# after 100 steps; a wrong grain order, image or velocity frame gives 1e-2 or more.
"$G" generate -q "$SC" --initial a.h5 --frame 3 "${S[@]}" -o b.h5 && ok || bad "--initial a.h5"
$PY - a.h5 b.h5 <<'PYEOF' && ok || bad "frame 3 is not b's start, or b strays from a"
import sys, h5py, numpy as np
a, b = (h5py.File(p, "r") for p in sys.argv[1:3])
for name in ("position", "velocity", "image", "angular_velocity"):
    x, y = a[f"particles/all/{name}/value"][3], b[f"particles/all/{name}/value"][0]
    ulps = 2e-15 if name == "position" else 0
    assert np.abs(x - y).max() <= ulps, f"{name}: max difference {np.abs(x - y).max()}"
    if name != "image":
        d = np.abs(a[f"particles/all/{name}/value"][5] - b[f"particles/all/{name}/value"][2]).max()
        assert d < 1e-4, f"{name} 100 steps on: {d}"
assert b["particles/all/box/edges/value"][0][2][0] == a["particles/all/box/edges/value"][3][2][0], "tilt"
PYEOF
# 2. The same frame through a LAMMPS dump (shortest round-trip decimals): the same bits.
"$G" export-lammps -q a.h5 -o a.dump && "$G" generate -q "$SC" --initial a.dump --frame 3 "${S[@]}" -o c.h5 &&
  ok || bad "--initial a.dump"
same_run b.h5 c.h5 "dump frame 3 and document frame 3 start different runs" 0
# 3. lammps-deck --initial writes that state as a data file (%.17g; the mass through
# LAMMPS's density, a few ulps: 1e-12 d after 100 steps is round-off, a wrong grain or
# tilt is 1e-3 or more); generate --initial of the data file runs the same.
"$G" lammps-deck -q "$SC" --initial a.h5 --frame 3 "${S[@]}" -o deck && ok || bad "lammps-deck --initial"
grep -q "^0 0.17999999999999972 0 xy xz yz" deck/data.grantraj && ok || bad "the deck's tilt: $(grep xy deck/data.grantraj)"
"$G" generate -q "$SC" --initial deck/data.grantraj "${S[@]}" -o d.h5 && ok || bad "--initial data file"
same_run b.h5 d.h5 "the data file starts a different run" 1e-12
# 4. Without --initial, lammps-deck's data file is the scene's packing: the same run.
"$G" lammps-deck -q "$SC" "${S[@]}" -o deck0 && "$G" generate -q "$SC" --initial deck0/data.grantraj "${S[@]}" -o e.h5 &&
  "$G" generate -q "$SC" "${S[@]}" -o f.h5 && ok || bad "packing through a data file"
same_run e.h5 f.h5 "the packing's data file starts a different run" 1e-12
# Bad input: the file named, exit 1, no output.
expect 1 "box is 6 x 6 x 6.*box.L = 7.*--set box.L=6" "box mismatch" -- "$G" generate -q "$SC" --initial a.h5 "${S[@]}" --set box.L=7 -o x.h5
no_output x.h5 "box mismatch"
expect 1 "--frame 40: the file has 26 frames: a.h5" "frame out of range" -- "$G" generate -q "$SC" --initial a.h5 --frame 40 "${S[@]}" -o x.h5
expect 2 "--frame requires --initial" "--frame alone" -- "$G" generate -q "$SC" --frame 3 "${S[@]}" -o x.h5
expect 1 "cannot open: nothing.data" "missing file" -- "$G" generate -q "$SC" --initial nothing.data "${S[@]}" -o x.h5
sed 's/# sphere/# atomic/' deck/data.grantraj >atomic.data
expect 1 "not atom_style sphere.*atomic.data:" "atom_style atomic" -- "$G" lammps-deck -q "$SC" --initial atomic.data -o deck2
sed '/^Atoms/,/^Velocities/{/^17 /d}' deck/data.grantraj >short.data
expect 1 "header says 225 atoms, the Atoms section has 224: short.data" "an atom missing" -- "$G" generate -q "$SC" --initial short.data "${S[@]}" -o x.h5
sed '/^Velocities/,$d' deck/data.grantraj >still.data
"$G" generate "$SC" --initial still.data "${S[@]}" -o g.h5 2>g.err && grep -q "still.data has no velocities" g.err &&
  ok || bad "no velocities: $(cat g.err)"
finish
