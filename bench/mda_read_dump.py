#!/usr/bin/python3
"""Times MDAnalysis' LAMMPS dump reader over a whole dump (helper of import_throughput.py).

Opens the dump with `MDAnalysis.Universe(dump, topology_format='LAMMPSDUMP',
format='LAMMPSDUMP')` (the topology comes from the first frame: ids and types), then
iterates every frame and touches all positions (and velocities, which the 2.4 reader
parses when vx vy vz are present). The import of MDAnalysis itself is not timed.
Prints one JSON line: {"wall": s, "cpu": s, "frames": T, "atoms": N, "checksum": x}.
"""
import json
import sys
import time
import warnings


def main():
    path = sys.argv[1]
    warnings.simplefilter("ignore")
    import MDAnalysis as mda  # noqa: E402  (not timed)

    w0, c0 = time.perf_counter(), time.process_time()
    u = mda.Universe(path, topology_format="LAMMPSDUMP", format="LAMMPSDUMP")
    checksum = 0.0
    frames = 0
    for ts in u.trajectory:
        checksum += float(ts.positions.sum())
        if ts.has_velocities:
            checksum += float(ts.velocities[:, 0].sum())
        frames += 1
    w1, c1 = time.perf_counter(), time.process_time()
    print(json.dumps({"wall": w1 - w0, "cpu": c1 - c0, "frames": frames, "atoms": u.atoms.n_atoms,
                      "checksum": checksum}))


if __name__ == "__main__":
    main()
