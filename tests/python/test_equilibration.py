"""Equilibration detection against its oracle, pymbar 3.1 (Debian's python3-pymbar):
grantraj.detect_equilibration gives pymbar's timeseries.detectEquilibration t0 exactly,
and its g equals pymbar's statisticalInefficiency of series[t0:] to 1e-9 relative
(detectEquilibration's own g and N_eff are float32: to 2.4e-7), on two synthetic
series with transients (every option: fast, nskip), on a generated run's pressure,
kinetic energy, coordination and elastic energy, and on a constant series. Then the
CLI: `show` prints those t0, `vpdf --skip-strain auto` skips to the latest of them,
`generate` warns by its rule, and a dump without the series is refused.

usage: PYTHONPATH=BUILD/python /usr/bin/python3 test_equilibration.py GRANTRAJ SOURCE_DIR
(exit 77, skipped, where pymbar is not installed)
"""
import os
import re
import subprocess
import sys
import tempfile
import warnings

import h5py
import numpy as np

from harness import check, finish  # tests/python/harness.py

try:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        from pymbar import timeseries
except ImportError:
    print("SKIPPED: pymbar is not installed (apt-get install python3-pymbar)")
    sys.exit(77)
import grantraj  # noqa: E402

cli, src = sys.argv[1], sys.argv[2]
F32 = 2 * 2.0**-23  # two float32 roundings (g, then N_eff)


def against_pymbar(x, what, fast=True, nskip=1):
    """Our (t0, g, n_eff) against pymbar's; returns pymbar's t0."""
    t0, g, n_eff = grantraj.detect_equilibration(x, fast=fast, nskip=nskip)
    pt, pg, pn = timeseries.detectEquilibration(x, fast=fast, nskip=nskip)
    T = len(x)
    ref = timeseries.statisticalInefficiency(x[pt:], fast=fast)
    check(t0 == pt, f"{what}: t0 {t0}, pymbar {pt}")
    check(abs(g - ref) <= 1e-9 * ref, f"{what}: g {g!r}, pymbar's statisticalInefficiency(x[t0:]) {ref!r}")
    check(abs(g - pg) <= F32 * pg, f"{what}: g {g!r}, pymbar's float32 {pg!r}")
    check(abs((T - t0 + 1) / g - pn) <= F32 * pn, f"{what}: (T - t0 + 1)/g {(T - t0 + 1) / g!r}, pymbar {pn!r}")
    check(n_eff == (T - t0) / g, f"{what}: n_eff {n_eff!r} is not (T - t0)/g")
    print(f"{what}: t0 {t0}, g {g:.6f}, n_eff {n_eff:.2f}; pymbar t0 {pt}, g {pg}")
    return pt


def ar1(n, phi, rng):
    x = np.empty(n)
    e = rng.normal(size=n)
    x[0] = e[0] / np.sqrt(1 - phi * phi)
    for i in range(1, n):
        x[i] = phi * x[i - 1] + e[i]
    return x


def synthetic():
    rng = np.random.default_rng(2)
    # An exponential transient of 10 sigma over 80 frames on AR(1) noise (phi = 0.8).
    a = ar1(3000, 0.8, rng) + 10 * np.exp(-np.arange(3000) / 80) / np.sqrt(1 - 0.64) + 4.0
    # A linear ramp over 400 frames, then white noise about 1.
    b = rng.normal(size=2000) * 0.1 + np.clip(np.arange(2000) / 400, 0, 1)
    for fast in (True, False):
        for nskip in (1, 7):
            against_pymbar(a, f"transient (fast {fast}, nskip {nskip})", fast, nskip)
            against_pymbar(b, f"ramp (fast {fast}, nskip {nskip})", fast, nskip)
    # A short series on which pymbar's count decides: (T - t0 + 1)/g is largest at t0 = 7,
    # (T - t0)/g at 6 (found among seeds 0..399 of this family; 4 of them differ).
    s = np.random.default_rng(258).normal(size=60) + 2 * np.exp(-np.arange(60) / 5)
    t0 = against_pymbar(s, "short series (seed 258)")
    g = np.array([grantraj.statistical_inefficiency(s[t:], fast=True) for t in range(59)])
    other = int(np.argmax((60 - np.arange(59)) / g))
    check(t0 == 7 and other == 6, f"short series: t0 {t0} by pymbar's count, {other} by (T - t0)/g")
    for fast in (True, False):
        g, ref = grantraj.statistical_inefficiency(a, fast=fast), timeseries.statisticalInefficiency(a, fast=fast)
        check(abs(g - ref) <= 1e-10 * ref, f"statistical_inefficiency (fast {fast}): {g!r}, pymbar {ref!r}")
    # A constant series: pymbar's (0, 1, 1).
    c = np.full(200, 2.0)
    check(grantraj.detect_equilibration(c) == (0, 1.0, 1.0), f"constant: {grantraj.detect_equilibration(c)}")
    check(tuple(timeseries.detectEquilibration(c)) == (0, 1, 1), "pymbar's constant series")
    # Integers are converted (a copy), as every array argument of the module is.
    ramp = np.arange(40) % 7
    check(grantraj.detect_equilibration(ramp) == grantraj.detect_equilibration(ramp.astype(np.float64)),
          "an int64 series gives the float64 one's result")
    for bad, what in ((np.array([1.0, np.nan, 2.0]), "NaN"), (np.array([1.0]), "one value")):
        try:
            grantraj.detect_equilibration(bad)
            check(False, f"{what}: accepted")
        except grantraj.DataError as e:
            check(True, what)
            print(f"{what}: DataError: {e}")


def run(args, cwd, code=0):
    p = subprocess.run([cli] + args, cwd=cwd, capture_output=True, text=True)
    check(p.returncode == code, f"{args}: exit {p.returncode}, not {code}: {p.stderr.strip()}")
    return p


def generated(tmp):
    # A transient in the frames: no preparation, from the last frame of a run sheared 10x
    # faster (the FIRE packing, at rest, reaches the demo's steady state within a frame:
    # t0 = 0 for every series). 552 grains, 401 frames.
    scene = os.path.join(src, "datasets", "scenes", "demo.toml")
    run(["generate", "-q", scene, "--set", "run.prep_strain=0", "--set", "run.prod_strain=0.5", "--set",
         "run.shear_rate=0.05", "--set", "run.snapshot_every=100", "-o", "hot.h5"], tmp)
    gen = run(["generate", scene, "--initial", "hot.h5", "--set", "run.prep_strain=0", "--set", "run.prod_strain=4",
               "--set", "run.snapshot_every=100", "-o", "run.h5"], tmp)
    with h5py.File(os.path.join(tmp, "run.h5"), "r") as f:
        o = f["observables"]
        strain = o["strain/value"][:]
        tr = np.trace(o["pressure_virial/value"][:], axis1=1, axis2=2) + np.trace(o["pressure_kinetic/value"][:],
                                                                                   axis1=1, axis2=2)
        series = {"pressure": o["pressure/value"][:] if "pressure" in o else tr / 3}
        check("pressure" not in o or np.allclose(series["pressure"], tr / 3, rtol=1e-12, atol=0),
              "the recorded pressure is tr(P_virial + P_kinetic)/3")
        for name in ("kinetic_energy", "coordination", "elastic_energy"):
            series[name] = o[name + "/value"][:]
    t0 = {name: against_pymbar(x, f"generated {name}") for name, x in series.items()}
    T = len(strain)
    # show: one line per series, with pymbar's t0 and g to the 4 digits printed.
    shown = run(["show", "--brief", "run.h5"], tmp).stdout
    for name, x in series.items():
        m = re.search(rf"^  {name} +t0 +(\d+)  strain (\S+) +g (\S+) +N_eff (\S+)$", shown, re.M)
        g = timeseries.statisticalInefficiency(x[t0[name]:], fast=True)
        check(m is not None and int(m[1]) == t0[name] and float(m[3]) == float(f"{g:.4g}"),
              f"show {name}: {m and m[0]!r}, pymbar t0 {t0[name]} g {g:.4g}")
    # --skip-strain auto: the latest t0 of pressure, kinetic energy and coordination.
    latest = max(t0[n] for n in ("pressure", "kinetic_energy", "coordination"))
    decider = next(n for n in ("pressure", "kinetic_energy", "coordination") if t0[n] == latest)
    run(["unshear", "-q", "run.h5", "-o", "u.h5"], tmp)
    v = run(["vpdf", "u.h5", "--skip-strain", "auto", "-o", "v.h5"], tmp)
    m = re.search(r"--skip-strain auto: (\S+), frame (\d+) of (\d+), decided by (\w+)", v.stderr)
    want = abs(strain[latest] - strain[0])
    check(m is not None and int(m[2]) == latest and int(m[3]) == T and m[4] == decider and
          abs(float(m[1]) - want) <= 1e-5 * want, f"vpdf --skip-strain auto: {v.stderr.strip()!r}, want {want} "
          f"frame {latest} by {decider}")
    with h5py.File(os.path.join(tmp, "v.h5"), "r") as f:
        used = f["analysis/velocity"].attrs["skip_strain"]
        check(used == want, f"vpdf's skip_strain attribute {used}, strain(t0) {want}")
    # generate's rule: "not steady" when the latest t0 is past 10% of the frames, and
    # "undecided" when it falls in the last quarter (the series too short to tell).
    warned = "the production is not steady: " + decider in gen.stderr
    undecided = "steadiness undecided: " + decider in gen.stderr
    check(warned == (0.1 * T < latest <= 0.75 * T) and undecided == (latest > 0.75 * T),
          f"generate warns {warned}/{undecided} with t0 {latest} of {T}: {gen.stderr.strip()}")
    check(latest > 0.1 * T, f"a run from a faster run's state is not steady at once: t0 {latest} of {T}")


def imported(tmp):
    dump = os.path.join(src, "datasets", "lammps", "sheared_box", "dump.sheared.gz")
    run(["import-lammps", "-q", dump, "--dt", "0.02", "-o", "imp.h5"], tmp)
    p = run(["vpdf", "imp.h5", "--skip-strain", "auto", "-o", "w.h5"], tmp, code=1)
    check("no pressure, kinetic_energy or coordination series" in p.stderr and "e.g. --skip-strain" in p.stderr,
          f"vpdf --skip-strain auto on an imported dump: {p.stderr.strip()}")
    check(not os.path.exists(os.path.join(tmp, "w.h5")), "no output after the refusal")


synthetic()
with tempfile.TemporaryDirectory() as tmp:
    generated(tmp)
    imported(tmp)
finish()
