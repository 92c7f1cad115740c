#!/usr/bin/python3
"""grantraj-export-gsd: a grantraj trajectory as a GSD file (HOOMD-blue's format, which
OVITO, freud and HOOMD read), with unshear's per-grain results.

Per frame: configuration/step and box, particles/N, position, image, velocity, mass,
diameter, typeid and types (LAMMPS type numbers as names), and, where the document has
them, log/particles/nonaffine_displacement and log/particles/fluctuation_velocity
(float64, as stored). GSD's schema stores positions and velocities as float32 (7
digits), centred on the box, and the box as Lx Ly Lz and the tilt factors
xy = b_x/Ly, xz = c_x/Lz, yz = c_y/Lz. Exit 1 with a message naming the file for
input it cannot export; 2 for a bad command line.

  grantraj-export-gsd u.h5 -o u.gsd [--every K]
"""
import argparse
import os
import sys

import numpy as np

PROG = "grantraj-export-gsd"


def fail(what, where):
    print(f"{PROG}: {what}: {where}", file=sys.stderr)
    sys.exit(1)


def hoomd_box(edges, where):
    a, b, c = edges
    if a[1] != 0 or a[2] != 0 or b[2] != 0:
        fail("the box is not lower-triangular (a along x, b in the xy plane), which GSD needs", where)
    lx, ly, lz = a[0], b[1], c[2]
    return [lx, ly, lz, b[0] / ly, c[0] / lz, c[1] / lz]


def export(path, out, every):
    import gsd.hoomd
    import h5py

    try:
        f = h5py.File(path, "r")
    except OSError as e:
        fail(f"cannot open as HDF5 ({e.__class__.__name__})", path)
    with f:
        if "particles/all/position/value" not in f:
            fail("no trajectory (/particles/all/position)", path)
        p = f["particles/all"]
        need = ["box/edges/value", "image/value", "id", "species", "diameter", "mass"]
        missing = [n for n in need if n not in p]
        if missing:
            fail("missing /particles/all/" + ", /particles/all/".join(missing), path)
        x, image = p["position/value"], p["image/value"]
        steps = p["position/step"][()]
        edges, origin = p["box/edges/value"], p["box/origin/value"] if "box/origin" in p else None
        species = p["species"][()]
        types = sorted(set(int(s) for s in species))
        typeid = np.searchsorted(types, species).astype(np.uint32)
        extra = {n: p[n + "/value"] for n in ("nonaffine_displacement", "fluctuation_velocity") if n in p}
        velocity = p["velocity/value"] if "velocity" in p else None
        temp = f"{out}.tmp-{os.getpid()}"
        try:
            with gsd.hoomd.open(temp, "wb") as t:
                for k in range(0, x.shape[0], every):
                    e = edges[k]
                    o = origin[k] if origin is not None else np.zeros(3)
                    s = gsd.hoomd.Snapshot()
                    s.configuration.step = int(steps[k])
                    s.configuration.box = hoomd_box(e, f"{path}: frame {k}")
                    s.particles.N = x.shape[1]
                    s.particles.types = [str(t_) for t_ in types]
                    s.particles.typeid = typeid
                    s.particles.position = (x[k] - (o + 0.5 * e.sum(axis=0))).astype(np.float32)
                    s.particles.image = image[k].astype(np.int32)
                    s.particles.mass = p["mass"][()].astype(np.float32)
                    s.particles.diameter = p["diameter"][()].astype(np.float32)
                    if velocity is not None:
                        s.particles.velocity = velocity[k].astype(np.float32)
                    for name, d in extra.items():
                        s.log["particles/" + name] = d[k]
                    t.append(s)
            os.replace(temp, out)
        finally:
            if os.path.exists(temp):
                os.unlink(temp)


def main():
    ap = argparse.ArgumentParser(prog=PROG, description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    ap.add_argument("input", help="grantraj trajectory document (run.h5, u.h5, ...)")
    ap.add_argument("-o", "--output", required=True, help="GSD file to write")
    ap.add_argument("--every", type=int, default=1, help="every K-th frame (default 1)")
    args = ap.parse_args()
    if args.every < 1:
        ap.error("--every must be at least 1")
    export(args.input, args.output, args.every)


if __name__ == "__main__":
    main()
