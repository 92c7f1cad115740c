#!/usr/bin/python3
"""The energy balance of the sheared box at the slow extreme (docs/physics.md j.9).

Runs the phi = 0.57, e_n = 0.7 scene on an L = 10 box at the sweep's seven shear rates (short
preparations and productions: about 4e5 steps in all, a few CPU minutes) with
record.energy_balance = true and writes, per rate, the production window's relative
residual r = (dE - (dW - dD)) / dW, the same with the Verlet term taken off E, and each
dissipation's share of dW. By hand, not in CI:

    datasets/validation/energy_balance.py build/tools/grantraj [OUT.tsv]
"""
import os
import subprocess
import sys
import tempfile
import time

import h5py

SCENE = os.path.join(os.path.dirname(__file__), "..", "scenes", "phi0.57_en0.7.toml")
# rate, preparation strain, production strain
RUNS = [(5e-3, 0.5, 0.5), (2e-3, 0.4, 0.4), (1e-3, 0.2, 0.2), (3e-4, 0.06, 0.1), (1e-4, 0.02, 0.05), (1e-5, 0.002, 0.01), (1e-6, 0.0005, 0.005)]
TERMS = ["dissipation_damping", "dissipation_sliding", "dissipation_projection", "dissipation_contact_ends"]


def run(grantraj, rate, prep, prod, out):
    steps = round(prod / (rate * 0.02))
    sets = {"box.L": 10, "run.shear_rate": rate, "run.prep_strain": prep, "run.prod_strain": prod,
            "run.snapshot_every": steps // 10, "record.velocity": "false", "record.energy_balance": "true"}
    cmd = [grantraj, "generate", SCENE, "-q", "-o", out]
    for k, v in sets.items():
        cmd += ["--set", f"{k}={v}"]
    start = os.times()
    subprocess.run(cmd, check=True)
    end = os.times()
    return end.children_user + end.children_system - start.children_user - start.children_system


def window(path):
    with h5py.File(path) as f:
        o = f["observables"]
        g = lambda k: o[k]["value"][:]
        e, w, v = g("energy"), g("shear_work"), g("verlet_energy")
        d = sum(g(k) for k in TERMS)
        parts = [g(k)[-1] - g(k)[0] for k in TERMS]
        dw, de, dd = w[-1] - w[0], e[-1] - e[0], d[-1] - d[0]
        r = (de - (dw - dd)) / dw
        r_verlet = (de - (v[-1] - v[0]) - (dw - dd)) / dw
        return r, r_verlet, [p / dw for p in parts], g("max_overlap").mean(), de / dw


def main():
    grantraj = sys.argv[1]
    out = sys.argv[2] if len(sys.argv) > 2 else os.path.join(os.path.dirname(__file__), "energy_balance.tsv")
    rows = ["shear_rate\tprep_strain\tprod_strain\tcpu_s\tresidual\tresidual_verlet\tdamping/W\tsliding/W"
            "\tprojection/W\tcontact_ends/W\tdE/W\tmean_max_overlap"]
    with tempfile.TemporaryDirectory() as tmp:
        for rate, prep, prod in RUNS:
            path = os.path.join(tmp, f"r{rate:g}.h5")
            cpu = run(grantraj, rate, prep, prod, path)
            r, rv, parts, ov, dew = window(path)
            rows.append(f"{rate:g}\t{prep:g}\t{prod:g}\t{cpu:.1f}\t{r:.3e}\t{rv:.3e}\t"
                        + "\t".join(f"{p:.4g}" for p in parts) + f"\t{dew:.3g}\t{ov:.3g}")
            print(rows[-1], flush=True)
    with open(out, "w") as f:
        f.write("\n".join(rows) + "\n")


if __name__ == "__main__":
    main()
