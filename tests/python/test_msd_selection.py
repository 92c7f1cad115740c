"""msd-tensor --frames A:B and --every K: the MSD tensor of the selected frames, over all
their origins, equals a direct numpy sum over the same frames of the same displacements
(to 1e-10 relative: FFT against a direct sum in double precision); D is fitted in lag
strain as without a selection; a selection too short for 4 frames is refused.

usage: /usr/bin/python3 test_msd_selection.py GRANTRAJ SOURCE_DIR
"""
import os
import subprocess
import sys
import tempfile

import h5py
import numpy as np
from harness import check, finish  # tests/python/harness.py

grantraj, src = sys.argv[1], sys.argv[2]
SCENE = os.path.join(src, "datasets", "scenes", "demo.toml")


def run(args, rc=0):
    p = subprocess.run([grantraj] + args, capture_output=True, text=True)
    check(p.returncode == rc, f"{args}: exit {p.returncode}, expected {rc}: {p.stderr.strip()}")
    return p


def direct_msd(u, lags):
    """<(u(t+m) - u(t))_a (u(t+m) - u(t))_b> over origins t and grains, [len(lags)][3][3]."""
    out = []
    for m in lags:
        d = u[m:] - u[:-m] if m else np.zeros_like(u)
        out.append(np.einsum("tna,tnb->ab", d, d) / (d.shape[0] * d.shape[1]))
    return np.array(out)


with tempfile.TemporaryDirectory() as tmp:
    run_h5, u_h5 = os.path.join(tmp, "run.h5"), os.path.join(tmp, "u.h5")
    # 120 grains, strain 0.4 + 4 with a frame every strain 0.025: 161 frames.
    run(["generate", SCENE, "-q", "--set", "box.L=5.2", "--set", "run.prep_strain=0.4",
         "--set", "run.prod_strain=4", "-o", run_h5])
    run(["unshear", "-q", run_h5, "-o", u_h5])
    with h5py.File(u_h5) as f:
        u_all = f["particles/all/nonaffine_displacement/value"][()]
    total = u_all.shape[0]
    for sel, first, last, every, blocks in [([], 0, total, 1, 2), (["--frames", "10:131"], 10, 131, 1, 2),
                                            (["--every", "3"], 0, total, 3, 2),
                                            (["--frames", "5:", "--every", "2"], 5, total, 2, 2)]:
        out = os.path.join(tmp, "m.h5")
        run(["msd-tensor", "-q", u_h5, "--blocks", str(blocks), "--fit-strain", "0.5,0.9", *sel, "-o", out])
        u = u_all[first:last:every]
        with h5py.File(out) as f:
            g = f["analysis/msd"]
            value, lag_strain = g["value"][()], g["lag_strain"][()]
            check(value.shape[0] == u.shape[0], f"{sel}: {value.shape[0]} lags for {u.shape[0]} frames")
            lags = [0, 1, 2, 7, u.shape[0] // 2, u.shape[0] - 1]
            ref = direct_msd(u, lags)
            err = np.abs(value[lags] - ref).max() / np.abs(ref).max()
            check(err < 1e-10, f"{sel}: msd against the direct sum, relative {err:.2e}")
            check(abs(lag_strain[1] - 0.025 * every) < 1e-12, f"{sel}: lag strain {lag_strain[1]} per frame")
            fit = f["analysis/diffusion/fit_strain"][()]
            check(abs(fit[0] - 0.5) < 0.025 * every and abs(fit[1] - 0.9) < 0.025 * every,
                  f"{sel}: fit window {fit} in lag strain")
            if sel:
                check(g.attrs["frames"] == f"{first}:{last}" and g.attrs["every"] == every,
                      f"{sel}: attributes {dict(g.attrs)}")
            else:
                check("frames" not in g.attrs, "no selection: no frames attribute")
    p = run(["msd-tensor", "-q", u_h5, "--frames", "0:3", "-o", os.path.join(tmp, "x.h5")], rc=1)
    check("selected by --frames/--every" in p.stderr, f"too few frames: {p.stderr.strip()}")
    run(["msd-tensor", "-q", u_h5, "--frames", "9:x", "-o", os.path.join(tmp, "x.h5")], rc=2)
    check(not os.path.exists(os.path.join(tmp, "x.h5")), "a refused selection writes nothing")
finish()
