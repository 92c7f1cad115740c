#!/usr/bin/python3
"""The Python side of msd_throughput.py, timed inside its own process (imports untimed).

  mda_msd.py h5py-read FILE [--field F]
      h5py's `ds[()]` of /particles/all/F/value (default F = nonaffine_displacement).
      Prints {"read": s, "cpu": s, "bytes": B, "sum": sum of squares}.

  mda_msd.py msd FILE [--field F] [--lags 1,10,100] [--out OUT.npy]
      MDAnalysis 2.4 EinsteinMSD(u, select='all', msd_type='xyz', fft=False) on the same
      non-affine displacements. They are fed in memory, the cheapest way there is:
        read     h5py ds[()]                               (float64 [T][N][3])
        convert  .astype(float32)                          (what MemoryReader stores anyway)
        universe Universe.empty(N) + load_new(a, format=MemoryReader, order='fac')
      `load` is the sum of the three. `msd` is EinsteinMSD(...).run() alone: the frame loop
      that copies positions into its [T][N][3] array and the windowed O(T^2) sum
      (_conclude_simple). Prints {"read", "convert", "universe", "load", "msd", "msd_cpu",
      "frames", "atoms", "lags": [...], "msd_at": [...]}; --out saves results.timeseries.

  mda_msd.py write-dump FILE OUT [--field F]
      Writes the same displacements as a LAMMPS text dump `id type xu yu zu` (%.17g, box
      0..100 on each axis: the 2.4 reader subtracts the box's lo from every position in
      float32, which would round them), the other way to feed MDAnalysis (untimed setup).

  mda_msd.py msd-dump DUMP [--lags ...]
      As `msd`, but loads DUMP: load = Universe(DUMP, topology_format='LAMMPSDUMP',
      format='LAMMPSDUMP', lammps_coordinate_convention='unwrapped') + transfer_to_memory().
"""
import argparse
import json
import sys
import time
import warnings


def field_path(f):
    return "particles/all/%s/value" % f


def h5py_read(a):
    import h5py
    import numpy as np

    with h5py.File(a.file, "r") as f:
        ds = f[field_path(a.field)]
        w0, c0 = time.perf_counter(), time.process_time()
        x = ds[()]
        w1, c1 = time.perf_counter(), time.process_time()
    print(json.dumps({"read": w1 - w0, "cpu": c1 - c0, "bytes": int(x.nbytes), "sum": float(np.square(x).sum())}))


def write_dump(a):
    import h5py

    with h5py.File(a.file, "r") as f:
        x = f[field_path(a.field)][()]
    t, n, _ = x.shape
    line = "%d 1 %.17g %.17g %.17g\n"
    ids = list(range(1, n + 1))
    with open(a.out, "w", buffering=1 << 22) as out:
        for k in range(t):
            out.write("ITEM: TIMESTEP\n%d\nITEM: NUMBER OF ATOMS\n%d\n" % (100 * k, n))
            out.write("ITEM: BOX BOUNDS pp pp pp\n0 100\n0 100\n0 100\n")
            out.write("ITEM: ATOMS id type xu yu zu\n")
            fr = x[k].tolist()
            out.write((line * n) % tuple(v for i, r in zip(ids, fr) for v in (i, r[0], r[1], r[2])))


def msd(a):
    warnings.simplefilter("ignore")
    import h5py
    import numpy as np
    import MDAnalysis as mda
    from MDAnalysis.analysis.msd import EinsteinMSD
    from MDAnalysis.coordinates.memory import MemoryReader

    w0 = time.perf_counter()
    if a.cmd == "msd-dump":
        u = mda.Universe(a.file, topology_format="LAMMPSDUMP", format="LAMMPSDUMP",
                         lammps_coordinate_convention="unwrapped")
        w1 = time.perf_counter()
        u.transfer_to_memory()
        w2 = w3 = time.perf_counter()
        t, n = u.trajectory.n_frames, u.atoms.n_atoms
    else:
        with h5py.File(a.file, "r") as f:
            x = f[field_path(a.field)][()]
        w1 = time.perf_counter()
        x32 = x.astype(np.float32)
        del x
        w2 = time.perf_counter()
        t, n, _ = x32.shape
        u = mda.Universe.empty(n, trajectory=False)
        u.load_new(x32, format=MemoryReader, order="fac")
        w3 = time.perf_counter()
    if u.trajectory.n_frames != t or u.atoms.n_atoms != n:
        sys.exit("mda_msd: MemoryReader holds %d frames of %d atoms" % (u.trajectory.n_frames, u.atoms.n_atoms))
    c3 = time.process_time()
    m = EinsteinMSD(u, select="all", msd_type="xyz", fft=False)
    m.run()
    w4, c4 = time.perf_counter(), time.process_time()
    ts = m.results.timeseries
    lags = [int(s) for s in a.lags.split(",") if s] if a.lags else []
    lags = [l for l in lags if 0 <= l < t]
    if a.out:
        np.save(a.out, ts)
    print(json.dumps({"read": w1 - w0, "convert": w2 - w1, "universe": w3 - w2, "load": w3 - w0,
                      "msd": w4 - w3, "msd_cpu": c4 - c3, "frames": t, "atoms": n, "lags": lags,
                      "msd_at": [float(ts[l]) for l in lags]}))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("h5py-read")
    r.add_argument("file")
    r.add_argument("--field", default="nonaffine_displacement")
    m = sub.add_parser("msd")
    m.add_argument("file")
    m.add_argument("--field", default="nonaffine_displacement")
    m.add_argument("--lags", default="", help="comma-separated lags whose MSD is printed")
    m.add_argument("--out", help="save results.timeseries here (.npy)")
    w = sub.add_parser("write-dump")
    w.add_argument("file")
    w.add_argument("out")
    w.add_argument("--field", default="nonaffine_displacement")
    d = sub.add_parser("msd-dump")
    d.add_argument("file")
    d.add_argument("--lags", default="")
    d.add_argument("--out")
    a = ap.parse_args()
    {"h5py-read": h5py_read, "msd": msd, "msd-dump": msd, "write-dump": write_dump}[a.cmd](a)


if __name__ == "__main__":
    main()
