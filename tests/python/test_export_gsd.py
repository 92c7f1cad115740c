"""tools/export_gsd.py: a grantraj trajectory as GSD, read back with Debian's gsd module:
every written frame's step, box (HOOMD's Lx Ly Lz and tilt factors), types, positions
(float32, centred on the box: the same unwrapped positions to float32 rounding),
images, velocities, masses and diameters, and unshear's u and dv (float64, exact) in
the frame's log. Bad input: exit 1 naming the file, no output left; exit 2 for a bad
command line.

usage: /usr/bin/python3 test_export_gsd.py GRANTRAJ SOURCE_DIR
"""
import os
import subprocess
import sys
import tempfile

import gsd.hoomd
import h5py
import numpy as np
from harness import check, finish  # tests/python/harness.py

grantraj, src = sys.argv[1], sys.argv[2]
script = os.path.join(src, "tools", "export_gsd.py")


with tempfile.TemporaryDirectory() as tmp:
    scene = open(os.path.join(src, "datasets", "scenes", "demo.toml")).read()
    lines = [("prod_strain = 2.0" if l.startswith("prod_strain =") else l) for l in scene.splitlines()]
    open(os.path.join(tmp, "scene.toml"), "w").write("\n".join(lines) + "\n")
    for args in (["generate", "-q", "scene.toml", "-o", "run.h5"], ["unshear", "-q", "run.h5", "-o", "u.h5"]):
        subprocess.run([grantraj] + args, cwd=tmp, check=True)
    p = subprocess.run([sys.executable, script, "u.h5", "-o", "u.gsd", "--every", "7"], cwd=tmp,
                       capture_output=True, text=True)
    check(p.returncode == 0, f"export: {p.stderr}")
    with h5py.File(os.path.join(tmp, "u.h5"), "r") as f, gsd.hoomd.open(os.path.join(tmp, "u.gsd"), "rb") as t:
        a = f["particles/all"]
        frames = range(0, a["position/value"].shape[0], 7)
        check(len(t) == len(frames), f"{len(t)} frames, expected {len(frames)}")
        types = sorted(set(a["species"][()].tolist()))
        for i, k in enumerate(frames):
            s = t[i]
            e, o = a["box/edges/value"][k], a["box/origin/value"][k]
            lx, ly, lz = e[0, 0], e[1, 1], e[2, 2]
            check(s.configuration.step == a["position/step"][k], f"frame {k}: step")
            box = np.array([lx, ly, lz, e[1, 0] / ly, e[2, 0] / lz, e[2, 1] / lz], dtype=np.float32)
            check(np.array_equal(np.asarray(s.configuration.box, dtype=np.float32), box), f"frame {k}: box")
            check(s.particles.types == [str(x) for x in types], f"frame {k}: types {s.particles.types}")
            check(np.array_equal(np.array(types)[s.particles.typeid], a["species"][()]), f"frame {k}: typeid")
            # Unwrapped positions agree to float32 rounding of coordinates of size L/2.
            xu = a["position/value"][k] + a["image/value"][k] @ e
            gu = s.particles.position.astype(float) + (o + 0.5 * e.sum(axis=0)) + s.particles.image @ e
            check(np.max(np.abs(gu - xu)) < 4 * np.finfo(np.float32).eps * lx, f"frame {k}: positions")
            check(np.array_equal(s.particles.image, a["image/value"][k]), f"frame {k}: images")
            check(np.array_equal(s.particles.velocity, a["velocity/value"][k].astype(np.float32)), f"frame {k}: v")
            check(np.array_equal(s.particles.mass, a["mass"][()].astype(np.float32)), f"frame {k}: mass")
            check(np.array_equal(s.particles.diameter, a["diameter"][()].astype(np.float32)), f"frame {k}: d")
            for name in ("nonaffine_displacement", "fluctuation_velocity"):
                check(np.array_equal(s.log["particles/" + name], a[name + "/value"][k]), f"frame {k}: {name}")
    # Bad input.
    open(os.path.join(tmp, "text.h5"), "w").write("not hdf5\n")
    for args, rc, what in ((["text.h5", "-o", "bad.gsd"], 1, "text.h5"), (["nope.h5", "-o", "bad.gsd"], 1, "nope.h5"),
                           (["u.h5", "-o", "bad.gsd", "--every", "0"], 2, "--every")):
        p = subprocess.run([sys.executable, script] + args, cwd=tmp, capture_output=True, text=True)
        check(p.returncode == rc and what in p.stderr, f"{args}: exit {p.returncode}, {p.stderr.strip()}")
    check(not [n for n in os.listdir(tmp) if n.startswith("bad.gsd")], "output left behind")

finish()
