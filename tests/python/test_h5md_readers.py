"""H5MD readers open what grantraj writes: MDAnalysis's H5MDReader (Debian's
python3-mdanalysis, convert_units=False: the units are reduced) reads the outputs of
`generate`, `import-lammps` and `unshear` frame by frame with the positions,
velocities, box (as MDAnalysis's [a, b, c, alpha, beta, gamma]) and time h5py reads,
and the generator's per-frame observables as ts.data. The layout keeps the analysis
results out of /observables, and a document in the earlier layout (results in
/observables/NAME, the generator's series in /observables/generator) still reads.

usage: /usr/bin/python3 test_h5md_readers.py GRANTRAJ SOURCE_DIR
"""
import os
import shutil
import subprocess
import sys
import tempfile
import warnings

import h5py
import numpy as np

warnings.simplefilter("ignore")  # MDAnalysis 2.4 imports deprecated modules on Python 3.11
from MDAnalysis.coordinates.H5MD import H5MDReader  # noqa: E402
from MDAnalysis.lib.mdamath import triclinic_box  # noqa: E402
from harness import check, finish  # tests/python/harness.py

grantraj, src = sys.argv[1], sys.argv[2]


def run(args, cwd):
    p = subprocess.run([grantraj] + args, cwd=cwd, capture_output=True, text=True)
    check(p.returncode == 0, f"{args}: exit {p.returncode}: {p.stderr.strip()}")
    return p


def against_h5py(path, what):
    """Every frame through MDAnalysis equals h5py's (float32 where MDAnalysis stores float32)."""
    r = H5MDReader(path, convert_units=False)
    with h5py.File(path, "r") as f:
        p = f["particles/all"]
        x, e, t = p["position/value"], p["box/edges/value"], p["position/time"]
        v = p["velocity/value"] if "velocity" in p else None
        check(r.n_frames == x.shape[0] and r.n_atoms == x.shape[1], f"{what}: {r.n_frames} frames, {r.n_atoms} atoms")
        for k, ts in enumerate(r):
            pos_ok = np.array_equal(ts.positions, x[k].astype(np.float32))
            vel_ok = v is None or np.array_equal(ts.velocities, v[k].astype(np.float32))
            box_ok = np.allclose(ts.dimensions, triclinic_box(*e[k]), rtol=1e-6)
            if not (pos_ok and vel_ok and box_ok and ts.time == t[k]):
                check(False, f"{what}: frame {k}: positions {pos_ok} velocities {vel_ok} box {box_ok} time {ts.time}")
                break
        else:
            check(True, "")
        if "observables" in f and len(f["observables"]):
            names = sorted(f["observables"])
            ts = r[r.n_frames - 1]
            check(all(np.array_equal(ts.data[n], f["observables"][n]["value"][-1]) for n in names),
                  f"{what}: observables per frame")
    r.close()


with tempfile.TemporaryDirectory() as tmp:
    scene = open(os.path.join(src, "datasets", "scenes", "demo.toml")).read()
    lines = [("prod_strain = 1.0" if l.startswith("prod_strain =") else l) for l in scene.splitlines()]
    open(os.path.join(tmp, "scene.toml"), "w").write("\n".join(lines) + "\n")
    run(["generate", "-q", "scene.toml", "-o", "run.h5"], tmp)
    run(["unshear", "-q", "run.h5", "-o", "u.h5"], tmp)
    run(["export-lammps", "run.h5", "-o", "run.dump"], tmp)
    run(["import-lammps", "-q", "run.dump", "-o", "imported.h5"], tmp)
    run(["vpdf", "-q", "u.h5", "-o", "v.h5"], tmp)
    run(["msd-tensor", "-q", "v.h5", "--blocks", "2", "--fit-strain", "0.1,0.3", "-o", "m.h5"], tmp)
    for name in ("run.h5", "imported.h5", "u.h5", "m.h5"):
        against_h5py(os.path.join(tmp, name), name)
    with h5py.File(os.path.join(tmp, "m.h5"), "r") as f:
        check(sorted(f["analysis"]) == ["diffusion", "msd", "unshear", "velocity"], f"/analysis: {sorted(f['analysis'])}")
        check(all("value" in f["observables"][n] for n in f["observables"]), "only H5MD elements in /observables")
        check(f["particles/all/position/value"].attrs.get("unit") is None, "no unit MDAnalysis would refuse")

    # The earlier layout: results in /observables/NAME, generator series in /observables/generator.
    old = os.path.join(tmp, "old.h5")
    run(["pack", "m.h5", "-o", "packed.h5"], tmp)
    shutil.copy(os.path.join(tmp, "packed.h5"), old)
    with h5py.File(old, "r+") as f:
        series = list(f["observables"])
        for name in list(f["analysis"]):
            f.move(f"analysis/{name}", f"observables/{name}")
        del f["analysis"]
        g = f.create_group("observables/generator")
        g["step"] = f["observables/coordination/step"][()]
        for name in series:
            f.move(f"observables/{name}/value", f"observables/generator/{name}")  # with its attributes
            del f[f"observables/{name}"]
    new_show = run(["show", "--brief", "m.h5"], tmp).stdout
    old_show = run(["show", "--brief", old], tmp).stdout
    def results(text):  # from the first result to the provenance
        lines = text.splitlines()
        return lines[[i for i, l in enumerate(lines) if l.startswith("self-diffusion")][0]:lines.index("provenance:")]
    check("coordination" in old_show and results(new_show) == results(old_show),
          f"show gives the same results for both layouts:\n{old_show}")
    run(["ktcompare", "-q", old, "-o", os.path.join(tmp, "k_old.h5")], tmp)
    run(["ktcompare", "-q", "m.h5", "-o", "k_new.h5"], tmp)
    with h5py.File(os.path.join(tmp, "k_old.h5"), "r") as a, h5py.File(os.path.join(tmp, "k_new.h5"), "r") as b:
        check(np.array_equal(a["analysis/kinetic_theory/xi"][()], b["analysis/kinetic_theory/xi"][()]),
              "ktcompare reads D and T from the earlier layout")

finish()
