#!/usr/bin/env bash
# Process-level tests of `grantraj ktcompare`: values against hand formulas (h5py),
# exit codes and messages, pipes, export.
# usage: test_ktcompare.sh GRANTRAJ SOURCE_DIR
set -u
source "$(dirname "$0")/harness.sh"
PY=/usr/bin/python3
# py DESC SCRIPT ARGS...: a python check that exits 0 on success and prints why otherwise.
py() {
  local desc=$1
  shift
  local out
  if out=$("$PY" - "$@" 2>&1); then ok; else bad "$desc: $out"; fi
}

# make_input PATH [drop...]: a document with D, T and the scene; named datasets left out.
make_input() {
  "$PY" - "$@" <<'EOF'
import sys, h5py, numpy as np
path, drop = sys.argv[1], set(sys.argv[2:])
D = np.array([[2.0e-4, 1e-7, -3.0e-5], [1e-7, 8.0e-5, -2e-7], [-3.0e-5, -2e-7, 1.2e-4]])
De = np.array([[2e-5, 1e-6, 4e-6], [1e-6, 9e-6, 1e-6], [4e-6, 1e-6, 1e-5]])
vals = {"analysis/diffusion/D": (D, "d^2/tau"), "analysis/diffusion/D_error": (De, "d^2/tau"),
        "analysis/velocity/T": (4e-6, "d^2/tau^2"), "analysis/velocity/T_error": (4e-7, "d^2/tau^2"),
        "parameters/scene/phi": (0.55, "1"), "parameters/scene/restitution": (0.7, "1"),
        "parameters/scene/diameter": (1.0, "d"), "parameters/scene/shear_rate": (1e-3, "1/tau")}
for k, v in [a.split("=") for a in drop if "=" in a]:
    vals[k] = (float(v), vals[k][1])
with h5py.File(path, "w") as f:
    for k, (v, unit) in vals.items():
        if k in drop or k.split("/")[1] in drop: continue
        f[k] = v
        f[k].attrs["unit"] = unit
EOF
}

make_input "$T/in.h5"

# --- values against the formulas, computed here independently ---
expect 0 'xi = D_yy / D_KT' "ktcompare runs, table on stderr" -- "$G" ktcompare "$T/in.h5" -o "$T/out.h5"
if [[ -z $("$G" ktcompare -q "$T/in.h5" -o "$T/out_q.h5" 2>&1) ]]; then ok; else bad "-q prints nothing"; fi
if [[ -z $("$G" ktcompare "$T/in.h5" -o "$T/out_s.h5" 2>/dev/null) ]]; then ok; else bad "stdout is empty with -o"; fi
py "values" "$T/out.h5" <<'EOF'
import sys, math, h5py, numpy as np
f = h5py.File(sys.argv[1], "r")
k = f["analysis/kinetic_theory"]
phi, e, d, rate, T, sT = 0.55, 0.7, 1.0, 1e-3, 4e-6, 4e-7
gf = (1 - 0.49 / 2) / (1 - 0.49) ** 3          # Carnahan-Starling at freezing
g0 = gf * (0.64 - 0.49) / (0.64 - phi)           # Torquato above 0.49
dkt = math.sqrt(math.pi) / (8 * (1 + e)) * d / (phi * g0) * math.sqrt(T)
D = f["analysis/diffusion/D"][()]; De = f["analysis/diffusion/D_error"][()]
xi = D[1, 1] / dkt
sxi = xi * math.sqrt((De[1, 1] / D[1, 1]) ** 2 + (sT / (2 * T)) ** 2)
emp = np.trace(D) / 3 / (0.05 * rate * d * d)
semp = math.sqrt(De[0, 0] ** 2 + De[1, 1] ** 2 + De[2, 2] ** 2) / 3 / (0.05 * rate * d * d)
th = D / (d * math.sqrt(T)); sth = np.sqrt(De ** 2 + (D * sT / (2 * T)) ** 2) / (d * math.sqrt(T))
want = {"g0": g0, "D_KT": dkt, "D_KT_error": dkt * sT / (2 * T), "xi": xi, "xi_error": sxi,
        "empirical_ratio": emp, "empirical_ratio_error": semp, "phi": phi, "restitution": e, "phi_c": 0.64,
        "diameter": d, "shear_rate": rate}
bad = []
for name, v in want.items():
    got = k[name][()]
    if abs(got - v) > 1e-12 * abs(v): bad.append(f"{name} = {got!r}, expected {v!r}")
for name, v in {"D_over_shear_scale": D / (rate * d * d), "D_over_shear_scale_error": De / (rate * d * d),
                "D_over_temperature_scale": th, "D_over_temperature_scale_error": sth}.items():
    got = k[name][()]
    if got.shape != (3, 3) or np.max(np.abs(got - v) / np.abs(v)) > 1e-12: bad.append(f"{name} = {got}, expected {v}")
units = {n: k[n].attrs.get("unit") for n in k if k[n].dtype.kind == "f"}
for n, u in units.items():
    if u is None: bad.append(f"{n} has no unit")
if units.get("D_KT") != "d^2/tau" or units.get("xi") != "1": bad.append(f"units {units}")
if k["g0_model"][()].decode() != "torquato": bad.append("g0_model")
if k["phi_source"][()].decode() != "/parameters/scene/phi": bad.append("phi_source")
if "analysis/diffusion/D" not in f or "parameters/scene/phi" not in f: bad.append("input not carried forward")
prov = f["parameters/provenance"]
if "ktcompare" not in prov[sorted(prov.keys(), key=int)[-1]].attrs["command_line"]: bad.append("no provenance record")
print("\n".join(bad)); sys.exit(1 if bad else 0)
EOF

expect 0 '' "chialvo-sundaresan" -- "$G" ktcompare -q --g0 chialvo-sundaresan "$T/in.h5" -o "$T/cs.h5"
py "chialvo-sundaresan g0" "$T/cs.h5" <<'EOF'
import sys, h5py
k = h5py.File(sys.argv[1], "r")["analysis/kinetic_theory"]
want = 5800 / 729 + 3509 / 540   # CS(0.55) + 0.58 0.55^2 / 0.09^1.5, by hand
sys.exit(0 if abs(k["g0"][()] - want) < 1e-12 * want and k["g0_model"][()] == b"chialvo-sundaresan" else 1)
EOF
# Options override the scene; a second run replaces the group it wrote.
expect 0 '' "options override" -- "$G" ktcompare -q --phi 0.3 --restitution 1 --diameter 2 --shear-rate 2e-3 --g0 carnahan-starling "$T/out.h5" -o "$T/ov.h5"
py "overrides" "$T/ov.h5" <<'EOF'
import sys, math, h5py
f = h5py.File(sys.argv[1], "r"); k = f["analysis/kinetic_theory"]
g0 = 0.85 / 0.7 ** 3
dkt = math.sqrt(math.pi) * 2 * math.sqrt(4e-6) / (16 * 0.3 * g0)   # e = 1: sqrt(pi) d sqrt(T)/(16 phi g0)
ok = abs(k["g0"][()] - g0) < 1e-13 * g0 and abs(k["D_KT"][()] - dkt) < 1e-13 * dkt
ok = ok and k["phi_source"][()] == b"--phi" and abs(k["D_over_shear_scale"][0, 0] - 2e-4 / 8e-3) < 1e-15
ok = ok and len(f["parameters/provenance"]) == 2
sys.exit(0 if ok else 1)
EOF

# phi from the trajectory (sum pi d^3/6 over the first cell) when the scene has none.
DUMP_GZ=$SRC/datasets/lammps/sheared_box/dump.sheared.gz
zcat "$DUMP_GZ" | head -n $((375 + 2 * 373)) >"$T/small.dump"
"$G" import-lammps -q --dt 0.02 "$T/small.dump" -o "$T/traj.h5"
"$PY" - "$T/traj.h5" <<'EOF'
import sys, h5py, numpy as np
with h5py.File(sys.argv[1], "a") as f:
    f["analysis/diffusion/D"] = np.diag([2e-4, 8e-5, 1.2e-4]); f["analysis/diffusion/D_error"] = np.full((3, 3), 1e-6)
    f["analysis/velocity/T"] = 4e-6; f["analysis/velocity/T_error"] = 4e-7
EOF
expect 0 '' "phi from the trajectory" -- "$G" ktcompare -q --restitution 0.9 --diameter 1 "$T/traj.h5" -o "$T/tk.h5"
py "phi from the trajectory" "$T/tk.h5" <<'EOF'
import sys, math, h5py, numpy as np
f = h5py.File(sys.argv[1], "r"); k = f["analysis/kinetic_theory"]
dia = f["particles/all/diameter"][()]; edges = f["particles/all/box/edges/value"][0]
want = (math.pi / 6 * np.sum(dia ** 3)) / abs(np.linalg.det(edges))
sys.exit(0 if abs(k["phi"][()] - want) < 1e-13 and k["phi_source"][()] == b"trajectory frame 0" else 1)
EOF

# The whole chain of the design, where its tools are built: the producers' names and
# shapes must be the ones ktcompare reads (the small dump needs --blocks 2).
if "$G" help msd-tensor >/dev/null 2>&1 && "$G" help vpdf >/dev/null 2>&1; then
  "$G" import-lammps -q --dt 0.02 "$DUMP_GZ" | "$G" unshear -q | "$G" msd-tensor -q --blocks 2 | "$G" vpdf -q |
    "$G" ktcompare -q --restitution 0.9 --diameter 1 -o "$T/chain.h5"
  py "import | unshear | msd-tensor | vpdf | ktcompare" "$T/chain.h5" <<'EOF2'
import sys, math, h5py
k = h5py.File(sys.argv[1], "r")["analysis/kinetic_theory"]
ok = all(math.isfinite(k[n][()]) and k[n][()] > 0 for n in ("xi", "xi_error", "D_KT", "empirical_ratio"))
sys.exit(0 if ok and k["phi_source"][()] == b"trajectory frame 0" else 1)
EOF2
fi

# --- pipes and export ---
out=$(cat "$T/in.h5" | "$G" ktcompare -q | "$G" show -)
if grep -q '/analysis/kinetic_theory/xi ' <<<"$out" && grep -q 'ktcompare' <<<"$out"; then ok; else bad "cat | ktcompare | show -: $out"; fi
out=$("$G" export -q "$T/out.h5" kinetic_theory)
if [[ $(sed -n 2p <<<"$out") == *'xi[1]'* && $(sed -n 2p <<<"$out") == *'D_KT[d^2/tau]'* && $(wc -l <<<"$out") -eq 3 ]]; then ok; else bad "export kinetic_theory: $out"; fi
out=$("$G" export "$T/out.h5" kinetic_theory/D_over_shear_scale)
# D_xx / (gdot d^2) = 2e-4 / 1e-3, rounded to the nearest double and printed with %.17g.
if [[ $(sed -n 3p <<<"$out" | cut -f1) == 0.20000000000000001 && $(wc -l <<<"$out") -eq 5 ]]; then ok; else bad "export D_over_shear_scale: $out"; fi

# --- bad data: exit 1, the dataset named, nothing written ---
make_input "$T/nod.h5" diffusion
expect 1 'missing /analysis/diffusion/D \(written by grantraj msd-tensor' "no diffusion group" -- "$G" ktcompare "$T/nod.h5" -o "$T/x1.h5"
no_output "$T/x1.h5" "no diffusion group"
make_input "$T/noT.h5" analysis/velocity/T_error
expect 1 'missing /analysis/velocity/T_error \(written by grantraj vpdf' "no T_error" -- "$G" ktcompare "$T/noT.h5" -o "$T/x2.h5"
make_input "$T/dense.h5" parameters/scene/phi=0.65
expect 1 'solid fraction 0.65 is not in \(0, phi_c = 0.64\).*: .*dense.h5:/parameters/scene/phi' "phi above phi_c" -- "$G" ktcompare "$T/dense.h5" -o "$T/x3.h5"
no_output "$T/x3.h5" "phi above phi_c"
expect 0 '' "--phi-c admits it" -- "$G" ktcompare -q --phi-c 0.7 "$T/dense.h5" -o "$T/x4.h5"
expect 1 'phi_c = 0.64.*--phi' "--phi at phi_c" -- "$G" ktcompare --phi 0.64 "$T/in.h5" -o "$T/x5.h5"
make_input "$T/noe.h5" parameters/scene/restitution
expect 1 'missing /parameters/scene/restitution: pass --restitution' "no restitution" -- "$G" ktcompare "$T/noe.h5" -o "$T/x6.h5"
expect 0 '' "restitution by option" -- "$G" ktcompare -q --restitution 0.7 "$T/noe.h5" -o "$T/x7.h5"
make_input "$T/nophi.h5" parameters/scene/phi
expect 1 'missing /parameters/scene/phi and no trajectory.*pass --phi' "no phi" -- "$G" ktcompare "$T/nophi.h5" -o "$T/x8.h5"
make_input "$T/cold.h5" analysis/velocity/T=0
expect 1 'temperature must be positive: .*cold.h5:/analysis/velocity/T' "T = 0" -- "$G" ktcompare "$T/cold.h5" -o "$T/x9.h5"
make_input "$T/negerr.h5" analysis/velocity/T_error=-1e-7
expect 1 'negative standard error: .*negerr.h5:/analysis/velocity/T_error' "negative error" -- "$G" ktcompare "$T/negerr.h5" -o "$T/x11.h5"
make_input "$T/nan.h5" parameters/scene/restitution=nan
expect 1 'non-finite value: .*nan.h5:/parameters/scene/restitution' "NaN restitution" -- "$G" ktcompare "$T/nan.h5" -o "$T/x12.h5"
expect 1 'not an HDF5' "not HDF5" -- "$G" ktcompare "$T/small.dump" -o "$T/x10.h5"

# --- bad command lines: exit 2 ---
expect 2 'grantraj ktcompare: .*--bogus' "unknown option" -- "$G" ktcompare --bogus "$T/in.h5" -o "$T/y1.h5"
expect 2 'restitution' "restitution 0" -- "$G" ktcompare --restitution 0 "$T/in.h5" -o "$T/y2.h5"
expect 2 'restitution' "restitution above 1" -- "$G" ktcompare --restitution 1.5 "$T/in.h5" -o "$T/y3.h5"
expect 2 'g0' "unknown g0 model" -- "$G" ktcompare --g0 berzi "$T/in.h5" -o "$T/y4.h5"
expect 2 'phi-c' "phi_c below freezing" -- "$G" ktcompare --phi-c 0.4 "$T/in.h5" -o "$T/y5.h5"
expect 2 'phi' "phi negative" -- "$G" ktcompare --phi -0.1 "$T/in.h5" -o "$T/y6.h5"
expect 2 'shear-rate' "shear rate 0" -- "$G" ktcompare --shear-rate 0 "$T/in.h5" -o "$T/y7.h5"
no_output "$T/y1.h5" "unknown option"
expect 0 'Example' "help ktcompare" -- "$G" help ktcompare

finish
