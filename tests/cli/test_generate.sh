#!/usr/bin/env bash
# Process-level tests of `grantraj generate` and `grantraj lammps-deck`: a small scene
# (tests/data/scene_generate.toml, 225 grains, 12000 steps, two flips) generated and read
# back (show, export, h5py), determinism (also across thread counts), kill -9 / SIGTERM /
# SIGINT + --resume giving the same bytes as an uninterrupted run, bad scenes and command
# lines, and the LAMMPS deck run with `mpirun -np 2 lmp` and imported.
# usage: test_generate.sh GRANTRAJ SOURCE_DIR
set -u
source "$(dirname "$0")/harness.sh"
PY=/usr/bin/python3
S=$SRC/tests/data/scene_generate.toml
FRAMES=294 # production steps 250 .. 12000, a frame at every multiple of 40

# --- the command line ---
expect 0 'docs/scenes.md' "help generate" -- "$G" help generate
expect 0 'grantraj generate demo.toml \| grantraj unshear \| grantraj msd-tensor -o msd.h5' "help shows the pipeline" -- "$G" generate --help
expect 0 'mpirun -np 4 lmp -in in.lammps' "help lammps-deck" -- "$G" help lammps-deck
expect 2 'grantraj generate: .*--bogus' "unknown option" -- "$G" generate --bogus "$S"
expect 2 'grantraj generate: .*SCENE' "no scene" -- "$G" generate -o "$T/x.h5"
expect 2 'grantraj generate: --resume needs -o FILE' "--resume to stdout" -- "$G" generate "$S" --resume
expect 2 'grantraj lammps-deck: .*--output' "lammps-deck without -o" -- "$G" lammps-deck "$S"
no_output "$T/x.h5" "bad command line"

# --- a run, read back ---
mkdir -p "$T/a" "$T/b"
if (cd "$T/a" && "$G" generate "$S" -o run.h5 2>err); then ok; else bad "generate: $(cat "$T/a/err")"; fi
if grep -qE '^grantraj generate: 225 grains, 12000 steps \(250 preparation\), 294 frames, .* atom-steps/s, [0-9]+ neighbour-list rebuilds -> run.h5$' "$T/a/err"; then ok; else bad "summary line: $(cat "$T/a/err")"; fi
if [[ ! -e $T/a/run.h5.part && ! -e $T/a/run.h5.ckpt ]]; then ok; else bad "in-progress files left after a finished run"; fi
out=$("$G" show "$T/a/run.h5")
if grep -q "trajectory: 225 particles, $FRAMES frames" <<<"$out" && grep -q 'strain 0.056 .. 2.4, 2 flips' <<<"$out" &&
  grep -q '/observables/pressure_virial/value  *\[294\]\[3\]\[3\] \[m/(d\*tau^2)\]' <<<"$out" &&
  grep -qE '^regime, mean over frames: inertial number I 0\.[0-9]+, stiffness p d/kn [0-9.e-]+, ' <<<"$out" &&
  grep -q 'generate' <<<"$out"; then ok; else bad "show: $out"; fi
# What generate warned of is kept in its provenance record, and show prints it there.
nwarn=$(grep -c ': warning: ' "$T/a/err")
if [[ $nwarn -ge 1 && $(grep -c '^     warned: ' <<<"$out") -eq $nwarn ]] &&
  grep -q "^     warned: $(grep -m1 ': warning: ' "$T/a/err" | sed 's/^grantraj generate: warning: //' | cut -c1-40)" <<<"$out"
then ok; else bad "warnings recorded: $nwarn printed, show: $out"; fi
if [[ $("$G" export "$T/a/run.h5" coordination | wc -l) -eq $((FRAMES + 2)) ]]; then ok; else bad "export coordination"; fi
if "$PY" - "$T/a/run.h5" "$S" <<'EOF'; then ok; else bad "h5py cross-check of the generated file"; fi
import sys
import h5py
import numpy as np
f = h5py.File(sys.argv[1], "r")
pa, sc = f["/particles/all"], f["/parameters/scene"]
# One H5MD element per observable: /observables/NAME/{step, time, value}, sharing step and time.
ob = {n: f["/observables"][n]["value"] for n in f["/observables"]}
ob["step"], ob["time"] = f["/observables/coordination/step"], f["/observables/coordination/time"]
bad = []
def need(cond, what):
    if not cond:
        bad.append(what)
T, N = 294, 225
for name in ("position", "image", "velocity", "angular_velocity", "nonaffine_displacement_exact"):
    need(pa[name + "/value"].shape == (T, N, 3), name + " shape")
need("force" not in pa, "force is not recorded by this scene")
need(pa["position/value"].attrs["grantraj_unit"] == "d" and pa["velocity/value"].attrs["grantraj_unit"] == "d/tau", "units")
step = pa["position/step"][()]
need(np.array_equal(step, 280 + 40 * np.arange(T)), "steps 280, 320, ...")
need(np.allclose(pa["position/time"][()], 0.02 * step, rtol=1e-14), "time = step dt")
need(np.array_equal(pa["id"][()], np.arange(1, N + 1)), "ids 1..N")
need(np.all((pa["diameter"][()] >= 0.9) & (pa["diameter"][()] <= 1.1)), "diameters in [0.9, 1.1]")
need(np.allclose(pa["mass"][()], pa["diameter"][()] ** 3), "mass = d^3 (density 6/pi)")
le = pa["lees_edwards"]
edges = pa["box/edges/value"][()]
need(np.allclose(le["offset/value"][()] - le["flips/value"][()] * 6.0, edges[:, 2, 0], atol=1e-12), "offset = xz + flips Lx")
need(np.allclose(le["strain/value"][()], le["offset/value"][()] / 6.0, rtol=1e-15), "strain = offset / Lz")
need(np.allclose(le["strain/value"][()], 0.01 * 0.02 * step, rtol=1e-9), "strain = rate dt step")
need(le["flips/value"][-1] == 2, "two flips")
u = pa["nonaffine_displacement_exact/value"]
need(np.all(u[0] == 0) and np.abs(u[-1]).max() > 0.01, "exact non-affine displacement: 0 at the first frame, then grows")
need(np.array_equal(ob["step"][()], step), "observables' steps")
for name in ("time", "strain", "kinetic_energy", "kinetic_energy_lab", "rotational_energy", "elastic_energy",
             "coordination", "sliding_fraction", "max_overlap", "mean_overlap", "pressure", "inertial_number",
             "stiffness_number", "scaled_pressure"):
    need(ob[name].shape == (T,) and "unit" in ob[name].attrs, name)
for name in ("pressure_virial", "pressure_kinetic"):
    p = ob[name][()]
    need(p.shape == (T, 3, 3) and np.array_equal(p, p.transpose(0, 2, 1)), name + " symmetric [T][3][3]")
    need(np.all(np.trace(p, axis1=1, axis2=2) > 0), name + " positive trace")
# The kinetic pressure from the recorded velocities: sum m dv dv / V.
x, v, m = pa["position/value"][-1], pa["velocity/value"][-1], pa["mass"][()]
dv = v.copy()
dv[:, 0] -= 0.01 * (x[:, 2] - 0.0)
pk = (m[:, None, None] * dv[:, :, None] * dv[:, None, :]).sum(axis=0) / 216.0
need(np.allclose(pk, ob["pressure_kinetic"][-1], rtol=1e-12, atol=0), "pressure_kinetic recomputed")
need(np.isclose(ob["kinetic_energy"][-1], 0.5 * (m * (dv ** 2).sum(axis=1)).sum(), rtol=1e-12), "kinetic_energy recomputed")
need(np.all((ob["coordination"][()] > 1) & (ob["coordination"][()] < 8)), "coordination")
need(np.all(ob["max_overlap"][()] < 0.05), "small overlaps")
# The regime groups (docs/physics.md l), recomputed from the recorded tensors.
pt = (np.trace(ob["pressure_virial"][()], axis1=1, axis2=2) + np.trace(ob["pressure_kinetic"][()], axis1=1, axis2=2)) / 3
need(np.allclose(ob["pressure"][()], pt, rtol=1e-14, atol=0), "pressure = trace / 3")
dm, rho = pa["diameter"][()].mean(), 6 / np.pi
need(np.allclose(ob["inertial_number"][()], 0.01 * dm / np.sqrt(pt / rho), rtol=1e-12), "inertial number")
need(np.allclose(ob["stiffness_number"][()], pt * dm / 1.0, rtol=1e-12), "stiffness number p d / kn")
need(np.allclose(ob["scaled_pressure"][()], ob["inertial_number"][()] ** -2, rtol=1e-12), "p/(rho d^2 rate^2) = 1/I^2")
mo = ob["mean_overlap"][()]
need(np.all((mo > 0) & (mo <= ob["max_overlap"][()])), "0 < mean overlap <= max overlap")
need(abs(sc["phi"][()] - 0.55) < 0.01 and sc["phi"][()] == sc["packing/phi"][()], "achieved phi")
need(sc["packing/min_gap"][()] >= 0, "overlap-free packing")
need(sc["restitution"][()] == 0.7 and sc["shear_rate"][()] == 0.01 and sc["dt"][()] == 0.02, "ktcompare's names")
need(abs(sc["diameter"][()] - pa["diameter"][()].mean()) < 1e-12, "mean diameter")
need(len(sc["hash"][()].decode()) == 16 and "[run]" in sc["toml"][()].decode(), "canonical scene and hash")
need(sc["contact/en"][()] == 0.7 and sc["contact/gamma_n"].attrs["unit"] == "1/tau", "scene fields with units")
need(sc["run/checkpoint_every"][()] == 2000 and sc["record/nonaffine"][()] == 1, "run and record fields")
prov = f["/parameters/provenance/0"].attrs
need(prov["tool"] == "generate", "provenance")
for b in bad:
    print("FAIL:", b)
sys.exit(1 if bad else 0)
EOF

# --- determinism: the same command in another directory gives the same bytes ---
# (The provenance holds the command line, so the runs compared share it: b and c are
# `generate -q SCENE -o run.h5`, a is the same without -q.)
mkdir -p "$T/c"
(cd "$T/b" && "$G" generate -q "$S" -o run.h5)
(cd "$T/c" && "$G" generate -q "$S" -o run.h5)
if cmp -s "$T/b/run.h5" "$T/c/run.h5"; then ok; else bad "two runs differ"; fi
# Any number of threads: the same bytes (4260 grains, enough for 2 threads to share the
# steps; every grain sums its contact forces in one order whichever thread computes them).
sed -e 's/^L = .*/L = 16.0/' -e 's/^prep_strain = .*/prep_strain = 0.02/' -e 's/^prod_strain = .*/prod_strain = 0.06/' \
  -e 's/^force = .*/force = true/' "$S" >"$T/big.toml"
mkdir -p "$T/t1" "$T/t2"
(cd "$T/t1" && OMP_NUM_THREADS=1 "$G" generate -q ../big.toml -o run.h5)
(cd "$T/t2" && OMP_NUM_THREADS=2 "$G" generate -q ../big.toml -o run.h5)
if "$G" show "$T/t2/run.h5" | grep -q "trajectory: 4260 particles, 8 frames"; then ok; else bad "the 4260-grain run"; fi
if cmp -s "$T/t1/run.h5" "$T/t2/run.h5"; then ok; else bad "1 and 2 threads give different bytes"; fi
# To stdout, through a pipe; the temporary in-progress file is removed.
before=$(ls "${TMPDIR:-/tmp}" | grep -c '^grantraj-generate-')
if "$G" generate -q "$S" | "$G" show - | grep -q "trajectory: 225 particles, $FRAMES frames"; then ok; else bad "generate | show"; fi
if [[ $(ls "${TMPDIR:-/tmp}" | grep -c '^grantraj-generate-') -eq $before ]]; then ok; else bad "temporary .part left by a stdout run"; fi

# start_run DIR: generate in the background in DIR; waits until the first checkpoint exists.
start_run() {
  local dir=$1
  mkdir -p "$dir"
  (cd "$dir" && exec "$G" generate -q "$S" -o run.h5 2>err) &
  pid=$!
  for _ in $(seq 1 1000); do
    [[ -e $dir/run.h5.ckpt ]] && return 0
    kill -0 $pid 2>/dev/null || break
    sleep 0.01
  done
  bad "$dir: no checkpoint appeared"
  return 1
}

# --- kill -9 after the first checkpoint, then --resume: the same bytes ---
if start_run "$T/k9"; then
  kill -9 $pid
  wait $pid 2>/dev/null
  if [[ -e $T/k9/run.h5.part && ! -e $T/k9/run.h5 ]]; then ok; else bad "kill -9: no .part, or an output"; fi
  n=$("$G" show "$T/k9/run.h5.part" | sed -n 's/^trajectory: 225 particles, \([0-9]*\) frames$/\1/p')
  if [[ -n $n && $n -ge 43 && $n -lt $FRAMES ]]; then ok; else bad "the .part after kill -9 is readable with the frames before the kill: '$n'"; fi
  # h5py: the count of whole frames, and at least that many rows in the per-frame datasets
  # (more where the kill cut a frame short).
  if "$PY" -c "import h5py, sys; f = h5py.File(sys.argv[1], 'r'); n = int(sys.argv[2]); assert f['/particles/all'].attrs['grantraj_complete_frames'] == n; assert f['/particles/all/velocity/value'].shape[0] >= n and f['/observables/generator/step'].shape[0] >= n" "$T/k9/run.h5.part" "${n:-0}"; then ok; else bad "h5py reads the .part"; fi
  expect 1 'checkpoint of an interrupted run.*--resume' "a fresh run refuses to overwrite a checkpoint" -- \
    bash -c "cd '$T/k9' && '$G' generate '$S' -o run.h5"
  if (cd "$T/k9" && "$G" generate "$S" -o run.h5 --resume 2>err); then ok; else bad "resume after kill -9: $(cat "$T/k9/err")"; fi
  if grep -qE 'resumed at step [1-9][0-9]*000\)' "$T/k9/err"; then ok; else bad "resume summary: $(cat "$T/k9/err")"; fi
  if cmp -s "$T/a/run.h5" "$T/k9/run.h5"; then ok; else bad "kill -9 + resume differs from an uninterrupted run"; fi
  if [[ ! -e $T/k9/run.h5.part && ! -e $T/k9/run.h5.ckpt ]]; then ok; else bad "in-progress files left after resume"; fi
fi

# --- a second run on the same output while one runs: refused, the first's files untouched ---
if start_run "$T/lock"; then
  kill -STOP $pid # holds its lock while the second tries
  size=$(stat -c %s "$T/lock/run.h5.part")
  expect 1 'another grantraj generate is writing this output now' "a second writer refused" -- \
    bash -c "cd '$T/lock' && '$G' generate '$S' -o run.h5"
  if [[ $(stat -c %s "$T/lock/run.h5.part") -eq $size ]]; then ok; else bad "the second writer touched the first's .part"; fi
  expect 1 'the HDF5 file is being written .*HDF5_USE_FILE_LOCKING=FALSE' "show of a .part being written" -- \
    "$G" show "$T/lock/run.h5.part"
  if HDF5_USE_FILE_LOCKING=FALSE "$G" show "$T/lock/run.h5.part" | grep -q 'trajectory: 225 particles'; then ok; else
    bad "show of a .part being written, without HDF5's locking"; fi
  kill -CONT $pid
  if wait $pid && "$G" show "$T/lock/run.h5" | grep -q "trajectory: 225 particles, $FRAMES frames"; then ok; else
    bad "the first run, after the refused second, did not finish whole"; fi
  if [[ ! -e $T/lock/run.h5.lock ]]; then ok; else bad "the lock file left after the run"; fi
fi

# --- SIGTERM: a checkpoint, exit status 143, then --resume: the same bytes ---
if start_run "$T/term"; then
  kill -TERM $pid
  wait $pid
  rc=$?
  if [[ $rc -eq 143 ]]; then ok; else bad "SIGTERM: exit $rc, expected 143"; fi
  if grep -q 'stopped by SIGTERM at step [0-9]* of 12000.*checkpoint written to run.h5.ckpt; continue with: .*--resume' "$T/term/err"; then ok; else bad "SIGTERM message: $(cat "$T/term/err")"; fi
  if (cd "$T/term" && "$G" generate -q "$S" -o run.h5 --resume); then ok; else bad "resume after SIGTERM"; fi
  if cmp -s "$T/b/run.h5" "$T/term/run.h5"; then ok; else bad "SIGTERM + resume differs from an uninterrupted run"; fi
fi

# --- SIGINT (job control on, so that the background job does not ignore it): 130 ---
set -m
if start_run "$T/int"; then
  kill -INT $pid
  wait $pid
  rc=$?
  if [[ $rc -eq 130 ]]; then ok; else bad "SIGINT: exit $rc, expected 130"; fi
  if (cd "$T/int" && "$G" generate -q "$S" -o run.h5 --resume); then ok; else bad "resume after SIGINT"; fi
  if cmp -s "$T/b/run.h5" "$T/int/run.h5"; then ok; else bad "SIGINT + resume differs from an uninterrupted run"; fi
fi
set +m
# --resume without a checkpoint starts from step 0 (and says so).
mkdir -p "$T/fresh"
expect 0 'no checkpoint run.h5.ckpt: starting from step 0' "--resume without a checkpoint" -- \
  bash -c "cd '$T/fresh' && '$G' generate '$S' -o run.h5 --resume"
if cmp -s "$T/a/run.h5" "$T/fresh/run.h5"; then ok; else bad "--resume from nothing = a fresh run"; fi

# --- --extend: a finished run continued to a longer production = the longer run ---
# Strain 1.2 (6000 steps, a flip before the end and one after) extended to the scene's
# 2.35 gives b's bytes (b is `generate -q SCENE -o run.h5`, which the extension's command
# line is without --extend); then 0.5 -> 1.2 -> 2.35 in two extensions. Without the
# last segment's box schedule spanning to the next cut (plan.hpp) the bytes differ from
# the flip cut at strain 1.2 on.
mkdir -p "$T/ext" "$T/ext2"
expect 2 'grantraj generate: --extend needs -o FILE' "--extend to stdout" -- "$G" generate "$S" --extend
expect 1 'no finished run here to extend' "--extend without a file" -- \
  bash -c "cd '$T/ext' && '$G' generate -q '$S' -o run.h5 --extend"
if (cd "$T/ext" && "$G" generate -q "$S" -o run.h5 --set run.prod_strain=1.2 &&
  "$G" generate "$S" -o short.h5 --set run.prod_strain=1.2 -q && cp run.h5 before.h5 &&
  "$G" generate -q "$S" -o run.h5 --extend 2>err); then ok; else bad "--extend: $(cat "$T/ext/err")"; fi
if cmp -s "$T/b/run.h5" "$T/ext/run.h5"; then ok; else bad "strain 1.2 extended to 2.35 differs from a run of 2.35"; fi
if [[ ! -e $T/ext/run.h5.part && ! -e $T/ext/run.h5.ckpt ]]; then ok; else bad "in-progress files left after --extend"; fi
if (cd "$T/ext2" && "$G" generate -q "$S" -o run.h5 --set run.prod_strain=0.5 &&
  "$G" generate -q "$S" -o run.h5 --extend --set run.prod_strain=1.2 && "$G" generate -q "$S" -o run.h5 --extend) &&
  cmp -s "$T/b/run.h5" "$T/ext2/run.h5"; then ok; else bad "0.5 -> 1.2 -> 2.35 differs from a run of 2.35"; fi
# Refused, with the file untouched: another scene, a production not longer, a tool's
# output (unshear's links to the run's /parameters, end state included).
cp "$T/ext/short.h5" "$T/ext/short0.h5"
expect 1 'the run is of another scene \(hash [0-9a-f]{16}, .*changing run.prod_strain only: short.h5' "--extend of another scene" -- \
  bash -c "cd '$T/ext' && '$G' generate -q '$S' -o short.h5 --extend --set run.seed=4"
expect 1 'its production strain is 1.2, not shorter than run.prod_strain = 1.2: nothing to extend.*: short.h5' "--extend not longer" -- \
  bash -c "cd '$T/ext' && '$G' generate -q '$S' -o short.h5 --extend --set run.prod_strain=1.2"
if cmp -s "$T/ext/short0.h5" "$T/ext/short.h5"; then ok; else bad "a refused --extend changed the file"; fi
(cd "$T/ext" && "$G" unshear short.h5 -o unsheared.h5 2>/dev/null)
expect 1 '/parameters/generator links to another file: a tool.s output.*: unsheared.h5' "--extend of a tool's output" -- \
  bash -c "cd '$T/ext' && '$G' generate -q '$S' -o unsheared.h5 --extend --set run.prod_strain=2"
# At 2 threads (the 4260-grain scene): strain 0.03 extended to 0.06 = t1's 1-thread run.
mkdir -p "$T/ext_t2"
(cd "$T/ext_t2" && OMP_NUM_THREADS=2 "$G" generate -q ../big.toml -o run.h5 --set run.prod_strain=0.03 &&
  OMP_NUM_THREADS=2 "$G" generate -q ../big.toml -o run.h5 --extend)
if cmp -s "$T/t1/run.h5" "$T/ext_t2/run.h5"; then ok; else bad "2 threads: 0.03 extended to 0.06 differs from a 1-thread run of 0.06"; fi

# --- converge: to a stated accuracy, by extensions; the result is a plain run ---
# var_y's block error is 8 % at strain 1 (tests/data/scene_generate.toml): 10 % holds
# at the first check and at the second (strain 1.3 = 1.25 x 1, rounded up), so converge
# stops there, with the bytes of `generate --set run.prod_strain=1.3` (the same command
# line in another directory). T to 1 % is not reached within strain 2: exit 1, saying
# what it would cost.
mkdir -p "$T/cv" "$T/cv_plain" "$T/cv_budget"
expect 2 'grantraj converge: --target D_qq=2%: D_qq is not a result' "converge: bad target" -- \
  "$G" converge "$S" -o "$T/cv/x.h5" --target D_qq=2%
expect 2 'grantraj converge: converge needs -o FILE' "converge to stdout" -- "$G" converge "$S" --target T=2%
if (cd "$T/cv" && "$G" converge "$S" -o run.h5 --target var_y=10% --start-strain 1 2>err); then ok; else
  bad "converge: $(cat "$T/cv/err")"; fi
if grep -q 'every target held at 2 successive checks: run.h5 is a run of strain 1.3' "$T/cv/err" &&
  [[ $(grep -c $'\tvar_y=10%\t.*\t1\t' "$T/cv/run.h5.converge/checks.tsv") -eq 2 ]]; then ok; else
  bad "converge's checks: $(cat "$T/cv/err")"; fi
(cd "$T/cv_plain" && "$G" generate "$S" --set run.prod_strain=1.3 -o run.h5 -q)
if cmp -s "$T/cv/run.h5" "$T/cv_plain/run.h5"; then ok; else bad "converge's run differs from a plain one of its strain"; fi
# xi through ktcompare: converge's last value is the chain's on its run (a window and
# blocks that fit the short scene).
mkdir -p "$T/cv_xi"
(cd "$T/cv_xi" && "$G" converge "$S" -o run.h5 --target xi=60% --start-strain 1 --max-strain 2 --fit-strain 0.1,0.2 \
  --msd-blocks 4 2>err)
xi_chain=$("$G" unshear -q "$T/cv_xi/run.h5" | "$G" vpdf -q | "$G" msd-tensor -q --fit-strain 0.1,0.2 --blocks 4 |
  "$G" ktcompare -q | "$G" show - | sed -n 's/.*xi = D_yy\/D_KT = \([0-9.e+-]*\) +-.*/\1/p')
xi_cv=$(awk -F'\t' '$3 == "xi=60%" { v = $4 } END { printf "%.4g", v }' "$T/cv_xi/run.h5.converge/checks.tsv" 2>/dev/null)
if [[ -n $xi_chain && $xi_cv == "$xi_chain" ]]; then ok; else bad "converge's xi $xi_cv against the chain's $xi_chain: $(cat "$T/cv_xi/err")"; fi
# A LO,HI option followed at once by the input is one value, not three.
U=$T/fs_u.h5
"$G" unshear -q "$T/cv_xi/run.h5" -o "$U"
expect 0 '' "msd-tensor --fit-strain LO,HI INPUT" -- "$G" msd-tensor -q --blocks 4 --fit-strain 0.1,0.2 "$U" -o "$T/fs1.h5"
expect 0 '' "msd-tensor --fit-strain=LO,HI INPUT" -- "$G" msd-tensor -q --blocks 4 --fit-strain=0.1,0.2 "$U" -o "$T/fs2.h5"
expect 2 "grantraj msd-tensor: --fit-strain: '0.1,x' is not LO,HI" "msd-tensor --fit-strain 0.1,x" -- \
  "$G" msd-tensor -q --fit-strain 0.1,x "$U" -o "$T/fs3.h5"
expect 1 'not every target held within --max-strain 2: T=1% needs strain [0-9.]+ \(about [0-9.e+]+ CPU-s more.*: run.h5' \
  "converge: the budget" -- bash -c "cd '$T/cv_budget' && '$G' converge '$S' -o run.h5 --target T=1% --start-strain 1 --max-strain 2"

# --- bad scenes: exit 1 naming the key, before any work, no output ---
bad_scene() {
  local desc=$1 pat=$2 from=$3 to=$4
  sed "s|$from|$to|" "$S" >"$T/bad.toml"
  expect 1 "$pat" "$desc" -- "$G" generate "$T/bad.toml" -o "$T/bad.h5"
  no_output "$T/bad.h5" "$desc"
  if [[ ! -e $T/bad.h5.part ]]; then ok; else bad "$desc: .part left"; fi
}
bad_scene "unknown key" 'unknown key "contact.kn2".*bad.toml:[0-9]+' '^kn = 1.0' 'kn2 = 1.0'
bad_scene "phi 0.7" 'particles.phi = 0.7.*bad.toml:[0-9]+' '^phi = 0.55' 'phi = 0.7'
bad_scene "negative dt" 'run.dt.*bad.toml:[0-9]+' '^dt = 0.02' 'dt = -0.02'
bad_scene "dt above t_c/10" 'run.dt = 0.5 is above t_c/10.*bad.toml:[0-9]+' '^dt = 0.02' 'dt = 0.5'
bad_scene "mu < 0" 'contact.mu.*bad.toml:[0-9]+' '^mu = 0.5' 'mu = -0.1'

# --- the lees-edwards method: the same scene, positions in the orthogonal box ---
sed 's|^method = "deform"|method = "lees-edwards"|' "$S" >"$T/le.toml"
mkdir -p "$T/le"
if (cd "$T/le" && "$G" generate -q "$T/le.toml" -o run.h5 2>err); then ok; else bad "generate lees-edwards: $(cat "$T/le/err")"; fi
if "$PY" - "$T/le/run.h5" "$T/a/run.h5" <<'EOF'; then ok; else bad "lees-edwards run read back"; fi
import sys
import h5py
import numpy as np
le_f, de_f = h5py.File(sys.argv[1], "r"), h5py.File(sys.argv[2], "r")
pa, pd = le_f["/particles/all"], de_f["/particles/all"]
bad = []
def need(cond, what):
    if not cond:
        bad.append(what)
need(le_f["/parameters/scene/run/method"][()].decode() == "lees-edwards", "method recorded")
need(np.array_equal(pa["position/step"][()], pd["position/step"][()]), "same frames as the deform run")
x, edges = pa["position/value"][()], pa["box/edges/value"][()]
need(np.all((x[:, :, :2] >= 0) & (x[:, :, :2] < 6.0)), "x and y in the orthogonal box [0, 6)")
le = pa["lees_edwards"]
t = pa["position/time"][()]
need(np.allclose(le["offset/value"][()], 0.01 * 6.0 * t, rtol=0, atol=1e-12), "offset = rate Lz t exactly")
need(np.allclose(le["offset/value"][()] - le["flips/value"][()] * 6.0, edges[:, 2, 0], atol=1e-12), "offset = xz + flips Lx")
need(np.all(np.abs(edges[:, 2, 0]) <= 3.0 + 1e-12), "|xz| <= Lx/2")
# Unwrapped positions against the deform run from the same state: the methods differ only
# in fix deform's one-step tilt lag (gamma_dot dt Lz = 1.2e-3 d on the images across z),
# so the grains stay close (measured: 1.0e-3 d after 280 steps), far closer than the 0.3 d
# that one lost velocity shift would give by then, or a wrong image (6 d).
def unwrap(p, k):
    return p["position/value"][k] + p["image/value"][k] @ p["box/edges/value"][k]
dx = np.abs(unwrap(pa, 0) - unwrap(pd, 0)).max()
print("lees-edwards vs deform, first frame: max |dx_u| = %.3g d" % dx)
need(dx < 0.02, "first frame: lees-edwards vs deform unwrapped positions differ by %g" % dx)
if bad:
    sys.exit("; ".join(bad))
EOF
expect 1 'grantraj generate: .*no-such.toml' "missing scene file" -- "$G" generate "$T/no-such.toml" -o "$T/bad.h5"
expect 1 'output directory does not exist' "missing output directory" -- "$G" generate "$S" -o "$T/no/such/dir/run.h5"

# --- lammps-deck, and the deck run with MPI ---
expect 0 'mpirun -np 4 lmp -in in.lammps' "lammps-deck" -- "$G" lammps-deck "$S" -o "$T/deck"
if [[ -s $T/deck/in.lammps && -s $T/deck/data.grantraj ]] && grep -q '^225 atoms' "$T/deck/data.grantraj" &&
  grep -q 'fix shear all deform 1 xz erate 0.01 remap v flip yes' "$T/deck/in.lammps"; then ok; else bad "deck files"; fi
if [[ $(grep -c '^run ' "$T/deck/in.lammps") -eq 4 ]]; then ok; else bad "deck: preparation + 3 production runs (2 flips)"; fi
expect 1 'exists and is not empty.*--force' "lammps-deck into a non-empty directory" -- "$G" lammps-deck "$S" -o "$T/deck"
expect 0 '' "lammps-deck --force" -- "$G" lammps-deck -q "$S" -o "$T/deck" --force
expect 1 'lees-edwards.*no LAMMPS equivalent' "lammps-deck of a lees-edwards scene" -- "$G" lammps-deck "$T/le.toml" -o "$T/deck2"

LMP=$(command -v lmp || true)
MPIRUN=$(command -v mpirun || true)
if [[ -z $LMP || -z $MPIRUN ]]; then
  echo "SKIP: the LAMMPS MPI run (lmp or mpirun missing: install Debian's lammps and openmpi-bin)"
else
  export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
  if (cd "$T/deck" && "$MPIRUN" -np 2 "$LMP" -in in.lammps -log log.lammps -screen none >mpi.out 2>&1); then ok
  else bad "mpirun -np 2 lmp: $(tail -5 "$T/deck/mpi.out")"; fi
  if "$G" import-lammps -q "$T/deck/dump.lammps" --shear-rate 0.01 -o "$T/lmp.h5" 2>"$T/imp.err"; then ok; else bad "import-lammps: $(cat "$T/imp.err")"; fi
  out=$("$G" show "$T/lmp.h5")
  if grep -q "trajectory: 225 particles, $FRAMES frames" <<<"$out" && grep -q '2 flips' <<<"$out"; then ok; else bad "show of the LAMMPS run: $out"; fi
  # The first frame (step 280, 30 steps after the preparation) of both codes: the same
  # initial state; the two MPI ranks sum forces in another order, so they agree to
  # round-off grown over 280 steps (about 1e-13 d here), far inside 1e-6 d.
  if "$PY" - "$T/a/run.h5" "$T/lmp.h5" <<'EOF'; then ok; else bad "first frame: generator vs LAMMPS (mpirun -np 2)"; fi
import sys
import h5py
import numpy as np
def unwrapped(path, k):
    pa = h5py.File(path, "r")["/particles/all"]
    x, img, e = pa["position/value"][k], pa["image/value"][k], pa["box/edges/value"][k]
    return pa["position/step"][k], x + img @ e, pa["velocity/value"][k]
s0, x0, v0 = unwrapped(sys.argv[1], 0)
s1, x1, v1 = unwrapped(sys.argv[2], 0)
dx = np.abs(x0 - x1).max()
print(f"first frame (step {s0} / {s1}): max |dx_u| = {dx:.3g} d, max |dv| = {np.abs(v0 - v1).max():.3g}")
sys.exit(0 if s0 == s1 and dx < 1e-6 else 1)
EOF
fi
finish
