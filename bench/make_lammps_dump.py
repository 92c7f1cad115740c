#!/usr/bin/python3
"""Writes a synthetic, deterministic LAMMPS text dump of a sheared granular packing.

The dump looks like `dump custom ... id type x y z ix iy iz vx vy vz` of LAMMPS under
`fix deform ... xz erate ... remap v` with a triclinic box (`ITEM: BOX BOUNDS xy xz yz
pp pp pp`, bounding-box values) whose xz tilt grows and flips by -Lx when it passes
+Lx/2. Header items come in the fixed order LAMMPS writes (TIMESTEP, NUMBER OF ATOMS,
BOX BOUNDS, ATOMS), which MDAnalysis' reader relies on. Atom lines are written in an
order that is reshuffled every few frames (as LAMMPS' atom sorting does).

Only the format matters for the benchmark: the motion is a random walk plus the
affine shear flow, wrapped into the cell with consistent image flags, and
v_x = rate * (z - zlo - Lz/2) + noise with the wrapped z (remap v), so the importer
sees no flip-velocity defect.

Usage: make_lammps_dump.py OUT [--frames 1001] [--atoms 1078] [--digits 17] [--seed 1]
"""
import argparse
import math
import sys

import numpy as np


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("out", help="output path ('-' = stdout)")
    ap.add_argument("--frames", type=int, default=1001)
    ap.add_argument("--atoms", type=int, default=1078)
    ap.add_argument("--digits", type=int, default=17, help="significant digits of x y z vx vy vz (%%.Ng)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--phi", type=float, default=0.57, help="solid fraction (sets the box size)")
    ap.add_argument("--steps-per-frame", type=int, default=100)
    ap.add_argument("--dt", type=float, default=0.02, help="time per step (pass the same --dt to the importer)")
    ap.add_argument("--rate", type=float, default=0.01, help="shear rate, 1/time")
    a = ap.parse_args()

    n, nf = a.atoms, a.frames
    rng = np.random.default_rng(a.seed)
    L = (n * math.pi / 6.0 / a.phi) ** (1.0 / 3.0)  # cube of unit-diameter grains
    lx = ly = lz = L
    xlo = ylo = zlo = 0.0
    t_frame = a.steps_per_frame * a.dt
    # Unwrapped lab-frame positions; a uniform start is enough for a format benchmark.
    u = rng.uniform(0.0, L, size=(n, 3))
    ids = np.arange(1, n + 1, dtype=np.int64)
    types = 1 + (ids % 2)  # two species, as a bidisperse packing
    order = np.arange(n)
    diff_step = math.sqrt(2 * 0.01 * t_frame)  # D = 0.01 d^2/tau
    thermal = 0.5 * a.rate  # velocity fluctuation ~ rate * d, as in granular shear flows

    f = "%." + str(a.digits) + "g"
    line = "%d %d " + " ".join([f] * 3) + " %d %d %d " + " ".join([f] * 3) + "\n"
    frame_fmt = line * n
    out = sys.stdout if a.out == "-" else open(a.out, "w", buffering=1 << 22)
    tilt_cum = 0.0
    for k in range(nf):
        step = k * a.steps_per_frame
        # xz tilt in [-Lx/2, Lx/2], flipped by LAMMPS when it would leave that range.
        tilt_cum = a.rate * lz * step * a.dt
        xz = tilt_cum - lx * math.floor(tilt_cum / lx + 0.5)
        xy = yz = 0.0
        if k > 0:
            u += rng.normal(0.0, diff_step, size=(n, 3))
            u[:, 0] += a.rate * t_frame * (u[:, 2] - (zlo + 0.5 * lz))
        # Wrap u = x + ix a + iy b + iz c with a = (lx,0,0), b = (xy,ly,0), c = (xz,yz,lz).
        iz = np.floor((u[:, 2] - zlo) / lz)
        z = u[:, 2] - iz * lz
        y1 = u[:, 1] - iz * yz
        iy = np.floor((y1 - ylo - yz * (z - zlo) / lz) / ly)
        y = y1 - iy * ly
        x1 = u[:, 0] - iz * xz - iy * xy
        ix = np.floor((x1 - xlo - xz * (z - zlo) / lz - xy * (y - ylo) / ly) / lx)
        x = x1 - ix * lx
        v = rng.normal(0.0, thermal, size=(n, 3))
        v[:, 0] += a.rate * (z - zlo - 0.5 * lz)
        if k % 50 == 0:
            order = rng.permutation(n)
        cols = [ids, types, x, y, z, ix.astype(np.int64), iy.astype(np.int64), iz.astype(np.int64),
                v[:, 0], v[:, 1], v[:, 2]]
        values = []
        for c in cols:
            c = c[order]
            values.append(c.tolist())
        flat = [val for row in zip(*values) for val in row]
        bx_lo = xlo + min(0.0, xy, xz, xy + xz)
        bx_hi = xlo + lx + max(0.0, xy, xz, xy + xz)
        by_lo = ylo + min(0.0, yz)
        by_hi = ylo + ly + max(0.0, yz)
        g = "%.16e"
        out.write("ITEM: TIMESTEP\n%d\nITEM: NUMBER OF ATOMS\n%d\n" % (step, n))
        out.write("ITEM: BOX BOUNDS xy xz yz pp pp pp\n")
        out.write((g + " " + g + " " + g + "\n") % (bx_lo, bx_hi, xy))
        out.write((g + " " + g + " " + g + "\n") % (by_lo, by_hi, xz))
        out.write((g + " " + g + " " + g + "\n") % (zlo, zlo + lz, yz))
        out.write("ITEM: ATOMS id type x y z ix iy iz vx vy vz\n")
        out.write(frame_fmt % tuple(flat))
    if out is not sys.stdout:
        out.close()


if __name__ == "__main__":
    main()
