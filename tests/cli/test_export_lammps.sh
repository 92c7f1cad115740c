#!/usr/bin/env bash
# grantraj export-lammps: the dump reads back through import-lammps with the same
# positions, images, velocities and times bit for bit; LAMMPS itself reads every frame
# (read_dump + rerun) and writes the same unwrapped positions and velocities; per-grain
# q6 and unshear's u and dv come out as columns; bad input is refused cleanly.
# usage: test_export_lammps.sh GRANTRAJ SOURCE_DIR
set -u
source "$(dirname "$0")/harness.sh"
cd "$T" || exit 1
PY=/usr/bin/python3
sed -e 's/^prod_strain = .*/prod_strain = 2.0/' -e 's/^contacts = .*/contacts = false/' \
  -e 's/^stress = .*/stress = false/' "$SRC/datasets/scenes/demo.toml" >scene.toml
"$G" generate -q scene.toml -o run.h5 && "$G" unshear -q run.h5 -o u.h5 || { bad "generate, unshear"; finish; exit; }

# Round trip through import-lammps: bit for bit.
"$G" export-lammps u.h5 --every 4 -o u.dump && ok || bad "export-lammps"
head -9 u.dump | grep -q "^ITEM: BOX BOUNDS xy xz yz pp pp pp" && ok || bad "no triclinic box header"
grep -m1 "^ITEM: ATOMS" u.dump | grep -q "id type x y z ix iy iz vx vy vz radius mass ux uy uz dvx dvy dvz" && ok ||
  bad "columns: $(grep -m1 '^ITEM: ATOMS' u.dump)"
"$G" import-lammps -q u.dump -o back.h5 || bad "import-lammps of the export"
$PY - u.h5 back.h5 <<'PYEOF' && ok || bad "round trip through import-lammps"
import sys, h5py, numpy as np
a, b = h5py.File(sys.argv[1], "r"), h5py.File(sys.argv[2], "r")
for name in ("position", "image", "velocity"):
    x = a[f"particles/all/{name}/value"][::4]
    y = b[f"particles/all/{name}/value"][()]
    assert x.dtype == y.dtype and x.shape == y.shape and x.tobytes() == y.tobytes(), name
    for s in ("step", "time"):
        assert np.array_equal(a[f"particles/all/{name}/{s}"][::4], b[f"particles/all/{name}/{s}"][()]), name + s
print("bit for bit:", x.shape)
PYEOF

# LAMMPS reads it: every frame through rerun, written back at %.17g.
if command -v lmp >/dev/null; then
  first=$(sed -n '/^ITEM: TIMESTEP/{n;p;q}' u.dump)
  lmp -log none -screen none -in "$SRC/tests/lammps/rerun_export.in" -var dump u.dump -var first "$first" \
    -var out lmp.dump >lmp.out 2>&1 || { cat lmp.out; bad "lmp rerun of the export"; }
  "$G" import-lammps -q lmp.dump --dt 0.02 -o lmp.h5 2>/dev/null || bad "import of LAMMPS's own dump"
  $PY - u.h5 lmp.h5 <<'PYEOF' && ok || bad "LAMMPS's frames differ from the export"
import sys, h5py, numpy as np
a, b = h5py.File(sys.argv[1], "r"), h5py.File(sys.argv[2], "r")
def unwrapped(f, sl):
    x = f["particles/all/position/value"][sl]
    im = f["particles/all/image/value"][sl].astype(float)
    e = f["particles/all/box/edges/value"][sl]
    return x + np.einsum("tnk,tkd->tnd", im, e)
xa, xb = unwrapped(a, slice(None, None, 4)), unwrapped(b, slice(None))
assert xa.shape == xb.shape, (xa.shape, xb.shape)
# LAMMPS may remap a grain on a face into the cell: the unwrapped position is kept to rounding.
assert np.max(np.abs(xa - xb)) < 1e-9, np.max(np.abs(xa - xb))
assert np.array_equal(a["particles/all/velocity/value"][::4], b["particles/all/velocity/value"][()])
print("lammps frames:", xa.shape[0])
PYEOF
else
  echo "no lmp: the LAMMPS rerun check is skipped"
fi

# Per-grain q6: only q6's frames, its values in the last column.
"$G" q6 -q u.h5 --every 10 --per-particle -o q.h5 && "$G" export-lammps q.h5 --q6 -o q.dump && ok || bad "q6 export"
$PY - q.h5 q.dump <<'PYEOF' && ok || bad "the q6 column"
import sys, h5py, numpy as np
f = h5py.File(sys.argv[1], "r")
q = f["analysis/q6/per_particle/value"][()]
frames = [l for l in open(sys.argv[2]) if l.startswith("ITEM: TIMESTEP")]
assert len(frames) == q.shape[0], (len(frames), q.shape)
values, atoms = [], False
for line in open(sys.argv[2]):
    if line.startswith("ITEM:"):
        atoms = line.startswith("ITEM: ATOMS")
        assert not atoms or line.split()[-1] == "q6", line
    elif atoms:
        values.append(float(line.split()[-1]))
v = np.array(values).reshape(q.shape)
assert np.array_equal(np.isnan(v), np.isnan(q)) and np.array_equal(v[~np.isnan(v)], q[~np.isnan(q)])
PYEOF

# Bad input: exit 1, a message naming the file, no output left.
expect 1 "per-particle q6.*u.h5" "--q6 without q6 --per-particle" -- "$G" export-lammps u.h5 --q6 -o bad.dump
no_output bad.dump "--q6 without per-particle q6"
[[ -z $(compgen -G "bad.dump.tmp-*") ]] && ok || bad "a temporary left behind"
printf 'not hdf5\n' >text.h5
expect 1 "not an HDF5 file" "a text file" -- "$G" export-lammps text.h5 -o bad.dump
expect 2 "" "an unknown option" -- "$G" export-lammps u.h5 --nope
finish
