#!/usr/bin/python3
"""The module's MSD tensor against what a Python user has: MDAnalysis and numpy.

usage: PYTHONPATH=BUILD/python /usr/bin/python3 bench/python_msd.py [--frames 1001]
           [--atoms 1078] [--repeat 3] [--no-mdanalysis]

On the same displacements u [T][N][3] (a Brownian walk with a known anisotropic D,
cross term included; seeded, so every run has the same input), times:
  grantraj      grantraj.MSD(method='fft').compute(u, dt=1): all six components over all
                origins, then D with block errors (threads: all cores, and 1)
  direct        grantraj.MSD(method='direct'): the O(T^2) sum
  numpy-fft     the FFT algorithm written in numpy, vectorised over grains (rfft along
                time, all six components): what a user would write
  mdanalysis    MDAnalysis 2.4 EinsteinMSD(select='all', msd_type='xyz', fft=False) on a
                MemoryReader universe (float32, as MemoryReader stores it; loading
                untimed). tidynamics, its FFT backend, is not in Debian.
Each is the best of --repeat after an untimed call (direct and MDAnalysis: one call);
imports and data untimed. Prints the
table with each time over grantraj's, and checks that all give the same MSD (trace,
relative to its largest value: float64 paths to 1e-10, MDAnalysis's float32 to 1e-5).
"""
import argparse
import os
import time
import warnings

import numpy as np

import grantraj



def brownian(frames, atoms, seed=1):
    """u(t) with <du_i du_j> = 2 D_ij per unit time, D = L L^T."""
    d = np.array([[1.0, 0.0, 0.3], [0.0, 0.6, 0.0], [0.3, 0.0, 0.8]]) * 1e-3
    steps = np.random.default_rng(seed).normal(size=(frames - 1, atoms, 3)) @ np.linalg.cholesky(2 * d).T
    u = np.zeros((frames, atoms, 3))
    np.cumsum(steps, axis=0, out=u[1:])
    return u, d


def numpy_fft_msd(u):
    """M_ab(m) over all origins, [T][3][3]: the FFT algorithm in numpy (means removed)."""
    t = u.shape[0]
    x = u - u.mean(axis=0)
    size = 1 << (2 * t - 1).bit_length()
    f = np.fft.rfft(x, n=size, axis=0)
    out = np.empty((t, 3, 3))
    count = (t - np.arange(t)) * u.shape[1]
    for a in range(3):
        for b in range(a, 3):
            cross = np.fft.irfft((f[:, :, a].conj() * f[:, :, b]).sum(axis=1), n=size)[:t]
            p = (x[:, :, a] * x[:, :, b]).sum(axis=1)
            q = 2 * p.sum() - np.concatenate(([0.0], np.cumsum(p[:-1] + p[::-1][:-1])))
            out[:, a, b] = out[:, b, a] = (q - 2 * cross) / count
    return out


def mdanalysis_msd(u):
    warnings.showwarning = lambda *args, **kw: None  # 2.4 resets the filters on import (xdrlib)
    import MDAnalysis as mda
    from MDAnalysis.analysis.msd import EinsteinMSD
    from MDAnalysis.coordinates.memory import MemoryReader

    uni = mda.Universe.empty(u.shape[1], trajectory=False)
    uni.load_new(u.astype(np.float32), format=MemoryReader, order="fac")
    m = EinsteinMSD(uni, select="all", msd_type="xyz", fft=False)
    t0 = time.perf_counter()
    m.run()
    return time.perf_counter() - t0, m.results.timeseries


def best(f, repeat, warm=True):
    """Best wall time of `repeat` calls, after one untimed call (threads and plans made)."""
    if warm:
        f()
    times, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = f()
        times.append(time.perf_counter() - t0)
    return min(times), out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--frames", type=int, default=1001)
    ap.add_argument("--atoms", type=int, default=1078)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--no-mdanalysis", action="store_true")
    a = ap.parse_args()
    u, d_true = brownian(a.frames, a.atoms)
    fit = dict(dt=1.0, fit_time=(2.0, a.frames // 20))  # inside a block of T/8
    rows = []
    t, m = best(lambda: grantraj.MSD(blocks=8).compute(u, **fit), a.repeat)
    rows.append(("grantraj", f"MSD fft, {os.cpu_count()} threads", t, np.trace(m.msd, axis1=1, axis2=2)))
    t1, _ = best(lambda: grantraj.MSD(blocks=8, threads=1).compute(u, **fit), a.repeat)
    rows.append(("grantraj", "MSD fft, 1 thread", t1, None))
    td, md = best(lambda: grantraj.MSD(blocks=8, method="direct").compute(u, **fit), 1, warm=False)
    rows.append(("direct", "MSD direct O(T^2)", td, np.trace(md.msd, axis1=1, axis2=2)))
    tn, mn = best(lambda: numpy_fft_msd(u), a.repeat)
    rows.append(("numpy-fft", "numpy rfft, six components", tn, np.trace(mn, axis1=1, axis2=2)))
    if not a.no_mdanalysis:
        tm, mm = mdanalysis_msd(u)
        rows.append(("mdanalysis", "EinsteinMSD fft=False", tm, mm))
    ref = rows[0][3]
    print(f"MSD tensor of {a.frames} frames x {a.atoms} grains (float64), best of {a.repeat}:")
    print(f"{'':12} {'what':32} {'seconds':>9} {'/ grantraj':>11} {'max |dM|/max M':>15}")
    for name, what, secs, trace in rows:
        err = "" if trace is None else f"{np.abs(trace - ref).max() / np.abs(ref).max():.1e}"
        print(f"{name:12} {what:32} {secs:9.3f} {secs / rows[0][2]:11.1f} {err:>15}")
    print("D from grantraj (xx yy zz xz) vs the walk's:", " ".join(f"{v:.4g}" for v in m.D[[0, 1, 2, 0], [0, 1, 2, 2]]),
          "|", " ".join(f"{v:.4g}" for v in d_true[[0, 1, 2, 0], [0, 1, 2, 2]]))
    tol = {"direct": 1e-10, "numpy-fft": 1e-10, "mdanalysis": 1e-5}
    bad = [n for n, _, _, tr in rows if tr is not None and n in tol and np.abs(tr - ref).max() > tol[n] * np.abs(ref).max()]
    if bad:
        raise SystemExit("python_msd: MSDs differ: " + ", ".join(bad))


if __name__ == "__main__":
    main()
