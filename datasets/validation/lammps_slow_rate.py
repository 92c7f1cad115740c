#!/usr/bin/python3
"""The generator against LAMMPS at the slow extreme, grain by grain (issue 25, item 3).

One sheared state with contacts (the last frame of a short run of the phi = 0.586,
e_n = 0.7 scene at rate 1e-3, L = 10 by default), then three runs from it at rate 1e-6:
  G  grantraj generate --initial STATE
  L  LAMMPS (lmp, one rank) from the deck of grantraj lammps-deck --initial STATE
  S  the generator again, the box and every grain moved by a whole box length (box
     [L, 2L)^3): the same physics, other round-off (an ulp of 2L is twice one of L).
The start's velocity fluctuations and spins are scaled by 1e-6/1e-3 about the new
stream profile (at 1e-3's velocities grains would outrun the blow-up bound of 1000 rate
L); tangential springs start at zero in every run (no file carries them). Printed per
compared frame: max |dx| [d] and max |dv| [rate d] of G - L and G - S (positions
relative to the box origin, unwrapped as the LAMMPS cross-check test does), and the mean
overlap of G and L. Usage:

    datasets/validation/lammps_slow_rate.py GRANTRAJ [--L 10] [--steps 3000] [--every 500]
        [--prep-strain 0.2] [--workdir DIR] [--check TOL]

--check TOL exits 1 unless both max |dx| stay below TOL d (the CI test, tests/CMakeLists.txt:
1000 steps from strain 0.06; round-off grows to ~1e-12 d there, while a modelling
difference such as the one-step tilt lag shows as rate dt Lz = 2e-7 d or more).
"""
import argparse
import os
import subprocess
import sys
import tempfile

import h5py
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
SCENE = os.path.join(HERE, "..", "scenes", "phi0.586_en0.7.toml")
RATE, DT = 1e-6, 0.02


def sh(cmd, cwd):
    subprocess.run(cmd, cwd=cwd, check=True, stdout=subprocess.DEVNULL)


def sets(opts):
    out = []
    for k, v in opts.items():
        out += ["--set", f"{k}={v}"]
    return out


def unbounded(f, k):
    """Positions relative to the origin, unwrapped; the velocity of the unbounded image.
    The tilt part of a z image is the tilt the forces saw (one step behind the frame's)."""
    x = f["particles/all/position/value"][k] - f["particles/all/box/origin/value"][k]
    img = f["particles/all/image/value"][k].astype(float)
    e = f["particles/all/box/edges/value"][k]
    xu = x + img @ e
    xu[:, 0] -= img[:, 2] * RATE * DT * e[2, 2]
    vu = f["particles/all/velocity/value"][k].copy()
    vu[:, 0] += img[:, 2] * RATE * e[2, 2]
    return xu, vu


def mean_overlap(f, k):
    """Mean overlap of the touching pairs over the mean diameter (minimum image)."""
    x = f["particles/all/position/value"][k]
    e = f["particles/all/box/edges/value"][k]
    d = f["particles/all/diameter"][()]
    inv = np.linalg.inv(e)
    total, count = 0.0, 0
    for i in range(len(x) - 1):
        r = x[i + 1:] - x[i]
        s = r @ inv
        s -= np.round(s)
        dist = np.linalg.norm(s @ e, axis=1)
        ov = 0.5 * (d[i] + d[i + 1:]) - dist
        total += ov[ov > 0].sum()
        count += int((ov > 0).sum())
    return total / max(count, 1) / d.mean(), count


def rewrite_data(src, dst, shift=0.0, scale=None):
    """A data file with the box and every position moved by `shift` along x, y and z, and
    (scale = (rate_from, rate_to)) the velocities relative to the stream profile and the
    spins scaled by rate_to / rate_from about the profile of rate_to."""
    lines = open(src).read().split("\n")
    zlo, z, section = 0.0, {}, ""
    for line in lines:
        t = line.split()
        if len(t) == 4 and t[2] == "zlo":
            zlo = float(t[0])
        elif len(t) >= 1 and t[0][:1].isalpha():
            section = t[0]
        elif section == "Atoms" and len(t) >= 7:
            z[t[0]] = float(t[6]) - zlo
    out, section = [], ""
    for line in lines:
        t = line.split()
        if len(t) == 4 and t[2].endswith("lo"):
            line = f"{float(t[0]) + shift!r} {float(t[1]) + shift!r} {t[2]} {t[3]}"
        elif len(t) >= 1 and t[0][:1].isalpha():
            section = t[0]
        elif section == "Atoms" and len(t) >= 7 and shift:
            t[4:7] = [repr(float(v) + shift) for v in t[4:7]]
            line = " ".join(t)
        elif section == "Velocities" and len(t) == 7 and scale:
            (r0, r1), f = scale, scale[1] / scale[0]
            v = [float(x) for x in t[1:]]
            v[0] = (v[0] - r0 * z[t[0]]) * f + r1 * z[t[0]]
            v[1:] = [x * f for x in v[1:]]
            line = " ".join([t[0]] + [repr(x) for x in v])
        out.append(line)
    open(dst, "w").write("\n".join(out))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("grantraj")
    ap.add_argument("--L", type=float, default=10)
    ap.add_argument("--steps", type=int, default=3000)
    ap.add_argument("--every", type=int, default=500)
    ap.add_argument("--prep-strain", type=float, default=0.2)
    ap.add_argument("--workdir")
    ap.add_argument("--check", type=float)
    ap.add_argument("--lmp", default="lmp")
    a = ap.parse_args()
    work = a.workdir or tempfile.mkdtemp(prefix="slow-rate-")
    os.makedirs(work, exist_ok=True)
    run_all(os.path.abspath(a.grantraj), a, work)
    worst = table(a, work)
    if a.check is not None and not worst < a.check:
        print(f"FAIL: max |dx| {worst:.3e} d >= {a.check:g} d", file=sys.stderr)
        return 1
    return 0


def run_all(g, a, work):
    """hot.h5 (the sheared state), then G.h5, S.h5 and LAMMPS's L.h5 at the slow rate."""
    # The sheared state: rate 1e-3, a short production whose last frame is the start.
    hot = {"box.L": a.L, "run.shear_rate": 1e-3, "run.prep_strain": a.prep_strain, "run.prod_strain": 0.01,
           "run.snapshot_every": 100, "run.checkpoint_every": 0, "record.angular_velocity": "true"}
    sh([g, "generate", "-q", "--no-provenance", SCENE, "-o", "hot.h5"] + sets(hot), work)
    slow = dict(hot, **{"run.shear_rate": RATE, "run.prep_strain": 0, "run.prod_strain": a.steps * RATE * DT,
                        "run.snapshot_every": a.every})
    common = sets(slow)
    # The state as a data file, its fluctuations slowed to the new rate (at 1e-3's
    # velocities the grains would outrun the blow-up bound of 1000 rate L at once).
    sh([g, "lammps-deck", "-q", SCENE, "--initial", "hot.h5", "-o", "hotdeck", "--force"] + common, work)
    rewrite_data(os.path.join(work, "hotdeck", "data.grantraj"), os.path.join(work, "start.data"),
                 scale=(1e-3, RATE))
    rewrite_data(os.path.join(work, "start.data"), os.path.join(work, "shifted.data"), shift=a.L)
    gen = [g, "generate", "-q", "--no-provenance", SCENE, "--threads", "1", "--initial"]
    sh(gen + ["start.data", "-o", "G.h5"] + common, work)
    sh(gen + ["shifted.data", "-o", "S.h5"] + common, work)
    sh([g, "lammps-deck", "-q", SCENE, "--initial", "start.data", "-o", "deck", "--force"] + common, work)
    sh([a.lmp, "-in", "in.lammps", "-log", "log.lammps", "-screen", "none"], os.path.join(work, "deck"))
    sh([g, "import-lammps", "-q", "--no-provenance", "deck/dump.lammps", "--shear-rate", str(RATE), "-o", "L.h5"], work)


def table(a, work):
    """Prints the comparison; returns the largest max |dx| [d] of G - L and G - S."""
    G, Lm, S = (h5py.File(os.path.join(work, n), "r") for n in ("G.h5", "L.h5", "S.h5"))
    d = G["particles/all/diameter"][()].mean()
    with h5py.File(os.path.join(work, "hot.h5"), "r") as h:
        print(f"start: {G['particles/all/position/value'].shape[1]} grains, the last frame of {os.path.join(work, 'hot.h5')}"
              f" (rate 1e-3, strain {a.prep_strain + 0.01:g}), mean overlap {h['observables/mean_overlap/value'][-1]:.3e} d;"
              f" then {a.steps} steps at rate {RATE:g}; springs reset in all three runs")
    print(f"{'step':>6} {'G-L max|dx| [d]':>16} {'G-L max|dv| [rate d]':>21} {'G-S max|dx| [d]':>16}"
          f" {'G-S max|dv| [rate d]':>21} {'G overlap [d]':>14} {'L overlap [d]':>14}")
    steps_g = G["particles/all/position/step"][()]
    steps_l = list(Lm["particles/all/position/step"][()])
    worst = 0.0
    for k, step in enumerate(steps_g):
        if step not in steps_l:
            continue
        kl = steps_l.index(step)
        xg, vg = unbounded(G, k)
        xl, vl = unbounded(Lm, kl)
        xs, vs = unbounded(S, k)
        dl, dvl = np.abs(xg - xl).max() / d, np.abs(vg - vl).max() / (RATE * d)
        ds, dvs = np.abs(xg - xs).max() / d, np.abs(vg - vs).max() / (RATE * d)
        worst = max(worst, dl, ds)
        last = k == len(steps_g) - 1 or k == 0
        og = f"{mean_overlap(G, k)[0]:.6e}" if last else ""
        ol = f"{mean_overlap(Lm, kl)[0]:.6e}" if last else ""
        print(f"{step:>6} {dl:>16.3e} {dvl:>21.3e} {ds:>16.3e} {dvs:>21.3e} {og:>14} {ol:>14}")
    print(f"generator's own mean_overlap observable, last frame: {G['observables/mean_overlap/value'][-1]:.6e} d")
    return worst


if __name__ == "__main__":
    sys.exit(main())
