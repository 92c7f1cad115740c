"""A wall-driven flow from LIGGGHTS 3.8 (tests/liggghts/couette.in: plane Couette flow
between two rough walls, SI units), imported and analysed by grantraj, against an
independent numpy analysis of the same dump (wall_flow_reference.py).

Asserts: the z boundary recorded as "none"; unshear --mean-flow profile | vpdf --region
| msd-tensor --region give D_xx, D_yy, D_zz and the dv variances within 1e-3 of the
reference (measured: 1e-6 and 3e-5) and the bulk slope within 3 % (count-weighted against
an unweighted fit: 0.1 %); the default chain
(the imposed profile, here none) is flagged twice (the slope guard and msd-tensor's
advective alpha) while the profile chain is not; q6 refuses the walled box.
usage: test_wall_couette.py GRANTRAJ SOURCE_DIR
"""
import os
import shutil
import subprocess
import sys
import tempfile

import h5py
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from wall_flow_reference import WallFlow  # noqa: E402

G, SRC = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
DT = 5e-6
REGION = (0.00375, 0.00785)   # 3 d from the centres of the inner wall layers (0.775, 10.85 mm)
FIT_TIME = (0.0025, 0.01)     # lags 5..20 frames of 5e-4 s (lag strain ~0.3..1.1)
failures = []


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what)
    if not cond:
        failures.append(what)


def run(*args, expect=0):
    p = subprocess.run([G, *args], capture_output=True, text=True)
    if p.returncode != expect:
        sys.exit(f"grantraj {' '.join(args)}: exit {p.returncode}, expected {expect}\n{p.stderr}")
    return p.stderr


def main():
    if shutil.which("liggghts") is None:
        sys.exit("no liggghts on PATH (Debian: apt-get install liggghts)")
    tmp = tempfile.mkdtemp(prefix="grantraj_couette_")
    os.chdir(tmp)
    subprocess.run(["liggghts", "-log", "none", "-screen", "none", "-in",
                    os.path.join(SRC, "tests/liggghts/couette.in")], check=True)
    run("import-lammps", "-q", "dump.couette", "--dt", str(DT), "--type", "1", "-o", "run.h5")
    with h5py.File("run.h5", "r") as f:
        boundary = [b.decode() if isinstance(b, bytes) else b for b in f["particles/all/box"].attrs["boundary"]]
    check(boundary == ["periodic", "periodic", "none"], f"box boundary {boundary}")

    region = "%r,%r" % REGION
    err = run("unshear", "--mean-flow", "profile", "--region", region, "run.h5", "-o", "u.h5")
    check("not simple shear" not in err and "imposes none" not in err, "profile path: no slope warning")
    run("vpdf", "-q", "u.h5", "--region", region, "-o", "v.h5")
    err = run("msd-tensor", "v.h5", "--region", region, "--blocks", "4", "--fit-time", "%r,%r" % FIT_TIME,
              "-o", "m.h5")
    check("advective" not in err, "profile path: no advective-alpha warning")
    with h5py.File("m.h5", "r") as f:
        D = np.diag(f["analysis/diffusion/D"][()])
        var = f["analysis/velocity/variance"][()]
        slope = f["analysis/unshear/measured_shear_rate"][()]

    # export DOC msd: the lag columns first, as the README says.
    table = subprocess.run([G, "export", "m.h5", "msd"], capture_output=True, text=True, check=True).stdout.split("\n")
    header = table[1].split("\t")
    rows = np.loadtxt(table[2:], ndmin=2)
    check(header[:4] == ["lag_step", "lag_time[1/tau]".replace("1/", ""), "lag_strain[1]", "msd_xx[d^2]"],
          f"export msd columns {header[:4]}")
    check(rows.shape[0] == 161 and np.allclose(rows[:, 1], rows[:, 0] * DT) and rows[20, 0] == 2000,
          "export msd: lag_time = lag_step dt over 161 lags")

    ref = WallFlow("dump.couette", DT, [1])
    width = ref.diameter.mean() / 2
    lags = (int(round(FIT_TIME[0] / 5e-4)), int(round(FIT_TIME[1] / 5e-4)))
    D_ref, n_bulk = ref.diffusion(width, REGION, lags)
    var_ref = ref.variances(width, REGION)
    print(f"bulk grains {n_bulk}; D grantraj {D}, numpy {D_ref}; variance grantraj {var}, numpy {var_ref}")
    # The same estimators on the same numbers: only the order of sums differs, so 1e-3 is
    # loose; the issue asks 10 % (D_xx) and 3 % (D_yy, D_zz, variances).
    for i, c in enumerate("xyz"):
        check(abs(D[i] / D_ref[i] - 1) < 1e-3, f"D_{c}{c} {D[i]:.6g} vs numpy {D_ref[i]:.6g} within 1e-3")
        check(abs(var[i] / var_ref[i] - 1) < 1e-3, f"var dv_{c} {var[i]:.6g} vs numpy {var_ref[i]:.6g} within 1e-3")
    slope_ref = ref.bulk_slope(width, REGION)
    check(abs(slope / slope_ref - 1) < 0.03, f"measured shear rate {slope:.5g} vs numpy {slope_ref:.5g}")
    # Advection left in: D_xx of the default chain is tens of times larger.
    check(D[0] < 5 * D[2], f"D_xx/D_zz = {D[0] / D[2]:.3g} < 5 (no advection left)")

    # The default chain: the imposed profile (none: no tilt) leaves the mean flow in.
    err = run("unshear", "run.h5", "-o", "u0.h5")
    check("imposes none" in err, "imposed path on a wall-driven flow: the slope guard warns")
    err = run("msd-tensor", "u0.h5", "--region", region, "--blocks", "4", "--fit-time", "%r,%r" % FIT_TIME,
              "-o", "m0.h5")
    check("advective, not diffusive" in err, "imposed path: msd-tensor warns of advective alpha")
    err = run("import-lammps", "dump.couette", "--dt", str(DT), "--type", "1", "-o", "r50.h5")
    check("does not tilt" not in err, "import without --shear-rate: no rate warning")
    err = run("import-lammps", "dump.couette", "--dt", str(DT), "--type", "1", "--shear-rate", "50", "-o", "r50.h5")
    check("--shear-rate 50" in err and "does not tilt" in err, "--shear-rate for a box with no tilt: warned")
    err = run("q6", "u.h5", "-o", "q.h5", expect=1)
    check("z is not periodic" in err and not os.path.exists("q.h5"), "q6 refuses the walled box")
    shutil.rmtree(tmp)
    if failures:
        sys.exit(f"{len(failures)} failed")


main()
