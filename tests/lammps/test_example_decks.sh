#!/usr/bin/env bash
# LAMMPS's own granular example decks (Debian lammps-examples), shortened, with the dump
# line each lacks: pour/in.pour (a chute: grains poured, then gravity tilted),
# granular/in.pour.flatwall (two grain types poured onto a wall, pair_style granular)
# and granregion/in.granregion.box (a container that rotates and lets grains out).
# None is a sheared box, and in each the atom count changes. import-lammps must refuse
# each with a message naming the selections that import it; the longest run of frames
# with a constant count then imports (with --type for one type), and the chain
# unshear | vpdf | msd-tensor --fit-time runs on it, and q6 refuses its walls.
# usage: test_example_decks.sh GRANTRAJ SOURCE_DIR
set -u
source "$(dirname "$0")/../cli/harness.sh"
cd "$T" || exit 1
EX=/usr/share/lammps/examples
[[ -d $EX/pour && -d $EX/granular && -d $EX/granregion ]] ||
  { bad "no LAMMPS examples in $EX (apt-get install lammps-examples)"; finish; exit; }
DUMP='dump\t\tgt all custom 100 dump.txt id type x y z ix iy iz vx vy vz radius mass\ndump_modify\tgt sort id format float %.17g time yes\n'
# deck NAME SOURCE SED...: the deck with the dump line before its first run, then run.
deck() {
  local name=$1 src=$2; shift 2
  mkdir -p "$name"
  sed "$@" -e "0,/^run/s//${DUMP}run/" "$EX/$src" >"$name/in.deck"
  (cd "$name" && lmp -log none -screen none -in in.deck >lmp.out 2>&1) || { tail -5 "$name/lmp.out"; bad "$name: lmp"; return 1; }
  [[ -s $name/dump.txt ]] || { bad "$name: no dump"; return 1; }
}
# longest NAME: "A:B", the longest run of frames with one atom count.
longest() {
  awk '/^ITEM: NUMBER OF ATOMS/ {getline; n[k++] = $1}
       END {for (i = 0; i < k;) {j = i; while (j < k && n[j] == n[i]) j++; if (j - i > best) {best = j - i; a = i; b = j}; i = j}
            print a ":" b ":" n[a]}' "$1/dump.txt"
}
# check NAME FIT_TIME [IMPORT ARGS...]: FIT_TIME, the msd-tensor window (a few frames).
check() {
  local name=$1 fit=$2; shift 2
  expect 1 "the number of atoms changes.*--frames A:B.*--type" "$name: the default import" -- \
    "$G" import-lammps -q "$name/dump.txt" -o "$name/refused.h5"
  no_output "$name/refused.h5" "$name: refused import"
  IFS=: read -r a b count <<<"$(longest "$name")"
  "$G" import-lammps "$name/dump.txt" --frames "$a:$b" "$@" -o "$name/run.h5" 2>"$name/import.err" ||
    { cat "$name/import.err"; bad "$name: import of frames $a:$b"; return; }
  grep -q 'not fully periodic: .* recorded as boundary "none"' "$name/import.err" && ok || bad "$name: no warning about the walls"
  /usr/bin/python3 - "$name/run.h5" "$((b - a))" "$count" "$@" <<'PYEOF' && ok || bad "$name: imported shape"
import sys, h5py, numpy as np
f = h5py.File(sys.argv[1], "r")
frames, count = int(sys.argv[2]), int(sys.argv[3])
x = f["particles/all/position/value"]
species = f["particles/all/species"][()]
if "--type" in sys.argv[4:]:
    keep = [int(t) for t in sys.argv[sys.argv.index("--type") + 1].split(",")]
    assert set(species.tolist()) <= set(keep), set(species.tolist())
else:
    assert x.shape[1] == count, (x.shape, count)
assert x.shape[0] == frames, (x.shape, frames)
assert np.isfinite(x[()]).all()
PYEOF
  "$G" unshear -q "$name/run.h5" | "$G" vpdf -q | "$G" msd-tensor -q --blocks 2 --fit-time "$fit" \
    -o "$name/chain.h5" || { bad "$name: the chain"; return; }
  # Walls: q6 takes minimum images across every face, so it refuses a non-periodic box.
  expect 1 "is not periodic .walls: /particles/all/box@boundary" "$name: q6 on a walled box" -- "$G" q6 -q "$name/chain.h5" -o "$name/q6.h5"
  no_output "$name/q6.h5" "$name: refused q6"
  "$G" show --brief "$name/chain.h5" | grep -q "fitted over lag time .* \[tau\]" && ok ||
    bad "$name: show does not give the window in lag time: $("$G" show --brief "$name/chain.h5" | grep fitted)"
  /usr/bin/python3 - "$name/chain.h5" <<'PYEOF' && ok || bad "$name: results"
import sys, h5py, numpy as np
f = h5py.File(sys.argv[1], "r")
D = f["analysis/diffusion/D"][()]
assert np.isfinite(D).all() and (np.diag(D) > 0).all(), D
assert np.isfinite(f["analysis/velocity/T"][()])
PYEOF
}
deck pour pour/in.pour -e 's/pour 3000 1/pour 400 1/' -e 's/^run\t\t25000/run\t\t2000/' && check pour 0.2,0.4  # a frame every 0.1 tau
deck flatwall granular/in.pour.flatwall -e 's/pour 1500 \([12]\)/pour 150 \1/' -e 's/^run \+5000/run 3000/' &&
  check flatwall 0.2,0.4 --type 2  # 0.1 tau
# (its first run, the pouring, keeps its 5000 steps; the rotations are shortened)
deck box granregion/in.granregion.box -e '0,/^run/!s/^\(run[ \t]*\)5000/\11000/' && check box 1,3  # 0.5 tau
finish
