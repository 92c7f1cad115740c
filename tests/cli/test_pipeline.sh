#!/usr/bin/env bash
# The diffusion chain on a real LAMMPS run, through pipes: the shipped deck
# (datasets/lammps/sheared_box/in.lammps: 362 polydisperse grains, phi 0.55, e_n 0.7,
# mu 0.5) at shear rate 0.01 for strain 20, then
#   import-lammps | unshear | vpdf | msd-tensor | ktcompare
# and checks the paper's findings: D_xx > D_zz > D_yy > |D_xz|, alpha ~ 1.7-1.8 at lag
# strain < 0.2 and ~ 1 beyond strain 1.
# usage: test_pipeline.sh GRANTRAJ SOURCE_DIR
set -u
G=$1
SRC=$2
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
cd "$T" || exit 1
# Strain 2 of preparation and 20 of production at rate 0.01 (dt 0.02): ~6 s of LAMMPS.
if ! lmp -in "$SRC/datasets/lammps/sheared_box/in.lammps" -var srate 0.01 -var nprep 10000 -var nprod 100000 \
  -var ndump 250 -var fmt %.12g -var dumpfile "$T/dump.txt" -log none -screen none; then
  echo "0 passed, 1 failed (lmp)"
  exit 1
fi
"$G" import-lammps -q dump.txt | "$G" unshear -q | "$G" vpdf -q | "$G" msd-tensor -q --blocks 5 |
  "$G" ktcompare -q --restitution 0.7 -o out.h5
rc=("${PIPESTATUS[@]}")
if [[ ${rc[*]} != "0 0 0 0 0" ]]; then
  echo "0 passed, 1 failed (pipeline exit codes ${rc[*]})"
  exit 1
fi
# Determinism: the analysis again, from a file, in another directory, gives the same bytes.
mkdir -p again && "$G" import-lammps -q dump.txt -o imported.h5 && (cd again &&
  "$G" unshear -q ../imported.h5 | "$G" vpdf -q | "$G" msd-tensor -q --blocks 5 |
  "$G" ktcompare -q --restitution 0.7 -o out.h5)
(mkdir -p again2 && cd again2 && "$G" unshear -q ../imported.h5 | "$G" vpdf -q | "$G" msd-tensor -q --blocks 5 |
  "$G" ktcompare -q --restitution 0.7 -o out.h5)
same=0
cmp -s again/out.h5 again2/out.h5 && same=1
/usr/bin/python3 - "$T/out.h5" "$same" <<'PY'
import sys
import h5py
import numpy as np

f = h5py.File(sys.argv[1], "r")
passed, failed = 0, []
def check(cond, what):
    global passed
    if cond:
        passed += 1
    else:
        failed.append(what)
        print("FAIL:", what, file=sys.stderr)

D = f["analysis/diffusion/D"][()]
E = f["analysis/diffusion/D_error"][()]
print("D =", D.tolist(), "+-", E.tolist(), file=sys.stderr)
# Each inequality must hold by more than the combined error bars (not by luck).
def above(a, b, ea, eb):
    return a - b > np.hypot(ea, eb)
check(above(D[0, 0], D[2, 2], E[0, 0], E[2, 2]), "D_xx > D_zz")
check(above(D[2, 2], D[1, 1], E[2, 2], E[1, 1]), "D_zz > D_yy")
check(above(D[1, 1], abs(D[0, 2]), E[1, 1], E[0, 2]), "D_yy > |D_xz|")
m = f["analysis/msd"]
s, a = m["lag_strain"][()], m["alpha"][()]
early = a[(s > 0.04) & (s <= 0.2), 1].mean()
late = a[(s >= 1) & (s <= 8)][:, 1:].mean()
print(f"alpha_yy(strain<0.2) = {early:.3f}, alpha_yy,zz(1..8) = {late:.3f}", file=sys.stderr)
check(1.5 < early < 2.0, "alpha_yy near 1.8 below strain 0.2")
check(abs(late - 1.0) < 0.15, "alpha near 1 beyond strain 1")
check(bool(np.all(np.isfinite(E))) and bool(np.all(E[np.diag_indices(3)] > 0)), "error bars finite and positive")
kt = f["analysis/kinetic_theory"]
xi = kt["xi"][()]
print(f"xi = {xi:.3f} +- {kt['xi_error'][()]:.3f}, T = {f['analysis/velocity/T'][()]:.3g}", file=sys.stderr)
check(0.3 < xi < 10, "xi = D_yy/D_KT of order one (paper: 1..3)")
prov = [f[f"parameters/provenance/{i}"].attrs["tool"] for i in range(len(f["parameters/provenance"]))]
check(prov == ["import-lammps", "unshear", "vpdf", "msd-tensor", "ktcompare"], f"provenance chain {prov}")
check(sys.argv[2] == "1", "the same analysis twice gives the same bytes (OpenMP sums in a fixed order)")
# How long to run for 2 % on D_yy: the law needed = S (s / (0.02 D))^2 with S the
# imported run's strain (20 less a frame), recomputed here; the exponent is measured.
rl = f["analysis/diffusion/run_length"]
names = [n.decode() if isinstance(n, bytes) else n for n in rl.attrs["results"]]
acc = list(rl["accuracy"][()])
yy, two = names.index("D_yy"), acc.index(0.02)
S = rl["length"][()]
want = S * (E[1, 1] / (0.02 * D[1, 1])) ** 2
print(f"D_yy for 2 %: strain {rl['needed'][yy, two]:.4g} (this run {S:.4g}, exponent {rl['exponent'][yy]:.2f})",
      file=sys.stderr)
u = rl["length"].attrs["unit"]
check(19 < S <= 20 and (u.decode() if isinstance(u, bytes) else u) == "1", f"run length in strain: {S}")
check(abs(rl["needed"][yy, two] / want - 1) < 1e-12, "needed = S (s / (0.02 D_yy))^2")
check(np.isfinite(rl["exponent"][yy]), "the error's fall measured across the blocks")
print(f"{passed} passed, {len(failed)} failed")
sys.exit(1 if failed else 0)
PY
rc=$?
# show prints it, for the imported dump's chain.
if "$G" show "$T/out.h5" | grep -qE '^    D_yy +now +[0-9.]+%, needs( +[0-9.e+]+){4}   a = '; then echo "1 passed, 0 failed"; else
  echo "FAIL: show prints no run length for D_yy"; rc=1; fi
exit $rc
