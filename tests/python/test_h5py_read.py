"""h5py reads what grantraj writes: an imported LAMMPS dump checked value by value
against the dump text, plus the H5MD layout and units; `h5ls -r` shows it plainly.

usage: /usr/bin/python3 test_h5py_read.py GRANTRAJ SOURCE_DIR
"""
import gzip
import os
import subprocess
import sys
import tempfile

import h5py
import numpy as np
from harness import check, finish  # tests/python/harness.py

grantraj, src = sys.argv[1], sys.argv[2]
dump_gz = os.path.join(src, "datasets/lammps/sheared_box/dump.sheared.gz")


def read_dump(path, n_frames):
    """The first n_frames of a LAMMPS text dump: (steps, boxes, {column: [T][N]}), sorted by id."""
    steps, times, tilts, frames = [], [], [], []
    with gzip.open(path, "rt") as f:
        for _ in range(n_frames):
            line = f.readline()
            if line.startswith("ITEM: UNITS"):
                f.readline()
                line = f.readline()
            assert line.startswith("ITEM: TIME")
            times.append(float(f.readline()))
            assert f.readline().startswith("ITEM: TIMESTEP")
            steps.append(int(f.readline()))
            f.readline()
            n = int(f.readline())
            f.readline()
            bounds = [list(map(float, f.readline().split())) for _ in range(3)]
            tilts.append(bounds[1][2])
            cols = f.readline().split()[2:]
            data = np.array([f.readline().split() for _ in range(n)], dtype=float)
            data = data[np.argsort(data[:, cols.index("id")])]
            frames.append(data)
    data = np.stack(frames)
    return np.array(steps), np.array(times), np.array(tilts), {c: data[:, :, i] for i, c in enumerate(cols)}


with tempfile.TemporaryDirectory() as tmp:
    out = os.path.join(tmp, "run.h5")
    subprocess.run([grantraj, "import-lammps", "-q", dump_gz, "-o", out], check=True)
    steps, times, tilts, cols = read_dump(dump_gz, 101)
    with h5py.File(out, "r") as f:
        check(list(f["h5md"].attrs["version"]) == [1, 1], "h5md version is [1,1]")
        check(f["h5md/creator"].attrs["name"] == "grantraj", "creator name")
        p = f["particles/all"]
        pos = p["position/value"]
        check(pos.shape == (101, 362, 3), "position shape [T][N][3]")
        # The units MDAnalysis would refuse are grantraj_unit on the datasets it converts.
        check(pos.attrs["grantraj_unit"] == "d" and "unit" not in pos.attrs, "position unit")
        check(p["velocity/value"].attrs["grantraj_unit"] == "d/tau", "velocity unit")
        check(p["position/time"].attrs["grantraj_unit"] == "tau", "time unit")
        check(np.array_equal(p["id"][()], cols["id"][0].astype(np.int64)), "ids sorted ascending")
        check(np.array_equal(pos[()][..., 0], cols["x"]) and np.array_equal(pos[()][..., 2], cols["z"]),
              "positions equal the dump text exactly")
        check(np.array_equal(p["image/value"][()][..., 0], cols["ix"]), "image flags equal ix")
        check(np.array_equal(p["velocity/value"][()][..., 1], cols["vy"]), "velocities equal vy")
        check(np.array_equal(p["angular_velocity/value"][()][..., 2], cols["omegaz"]), "omegaz")
        check(np.array_equal(p["diameter"][()], cols["diameter"][0]), "diameters")
        check(np.array_equal(p["mass"][()], cols["mass"][0]), "masses")
        check(np.array_equal(p["position/step"][()], steps), "steps")
        check(np.array_equal(p["position/time"][()], times), "time from ITEM: TIME")
        info = [h5py.h5o.get_info(p[name].id).addr for name in
                ("position/step", "velocity/step", "box/edges/step", "lees_edwards/strain/step")]
        check(len(set(info)) == 1, "step is one dataset shared by hard links")
        edges = p["box/edges/value"][()]
        check(edges.shape == (101, 3, 3), "box edges [T][3][3]")
        check(np.allclose(edges[:, 2, 0], tilts, atol=1e-12), "row c = (xz, yz, Lz): c_x is the xz tilt")
        check(np.all(edges[:, 0, 1:] == 0) and np.allclose(edges[:, 0, 0], 7.0), "row a = (Lx, 0, 0)")
        strain = p["lees_edwards/strain/value"][()]
        check(abs(strain[-1] - strain[0] - 5.0) < 1e-9, "strain unwrapped across 5 flips")
        check(np.all(np.diff(strain) > 0), "strain increases monotonically")
        check(p["lees_edwards/flips/value"][-1] == 5, "5 flips counted")
        check(abs(p["lees_edwards/nominal_shear_rate"][()] - 1e-3) < 1e-12, "shear rate 1e-3 from the tilt history")
        check(int(p["lees_edwards/direction"][()]) == 0 and int(p["lees_edwards/normal"][()]) == 2,
              "flow x, gradient z")
        # Unwrapped z must be continuous: |dz| per frame small compared with Lz.
        zu = pos[()][..., 2] + p["image/value"][()][..., 2] * edges[:, None, 2, 2]
        check(np.abs(np.diff(zu, axis=0)).max() < 1.0, "unwrapped z continuous")
        prov = f["parameters/provenance/0"].attrs
        check(prov["tool"] == "import-lammps" and "import-lammps -q" in prov["command_line"], "provenance record")
        check(f["parameters/scene/dt"].attrs["unit"] == "tau", "scene parameters carry units")
    listing = subprocess.run(["h5ls", "-r", out], capture_output=True, text=True, check=True).stdout
    check("/particles/all/position/value Dataset {101/Inf, 362, 3}" in listing, "h5ls -r shows the trajectory")

finish()
