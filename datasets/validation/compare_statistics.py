"""Compares the grantraj and LAMMPS runs of crosscheck_statistics.sh (see there)."""
import sys

import h5py
import numpy as np

work = sys.argv[1]
BLOCKS = 10


def block_mean(x):
    """Mean and its standard error from BLOCKS contiguous blocks (frames are correlated)."""
    x = np.asarray(x, dtype=float)
    b = np.array([c.mean(axis=0) for c in np.array_split(x, BLOCKS)])
    return b.mean(axis=0), b.std(axis=0, ddof=1) / np.sqrt(BLOCKS)


rows = []
with h5py.File(f"{work}/grantraj.vpdf.h5") as g, h5py.File(f"{work}/lammps.vpdf.h5") as l:
    vg, vl = g["/analysis/velocity"], l["/analysis/velocity"]
    for i, c in enumerate("xyz"):
        rows.append((f"<dv_{c}^2>", vg["variance"][i], vg["variance_error"][i], vl["variance"][i], vl["variance_error"][i]))
    for i, c in enumerate("xyz"):
        rows.append((f"kurtosis_{c}", vg["excess_kurtosis"][i], vg["excess_kurtosis_error"][i],
                     vl["excess_kurtosis"][i], vl["excess_kurtosis_error"][i]))

with h5py.File(f"{work}/grantraj.h5") as g:
    obs = g["/observables"]  # one H5MD element per observable
    pg = obs["pressure_virial/value"][...].reshape(-1, 9)[:, [0, 4, 8, 2]]  # xx yy zz xz
    cg = obs["coordination/value"][...]
    steps_g = obs["coordination/step"][...]
lmp = np.loadtxt(f"{work}/deck/observables.lammps", comments="#")
lmp = lmp[np.isin(lmp[:, 0], steps_g)]  # the production frames only
pl = lmp[:, [1, 2, 3, 5]]
cl = lmp[:, 7]
for k, name in enumerate(["P_xx", "P_yy", "P_zz", "P_xz"]):
    mg, eg = block_mean(pg[:, k])
    ml, el = block_mean(pl[:, k])
    rows.append((name + " (virial)", mg, eg, ml, el))
mg, eg = block_mean(cg)
ml, el = block_mean(cl)
rows.append(("coordination", mg, eg, ml, el))

worst = 0.0
print(f"{'quantity':<18} {'grantraj':>24} {'LAMMPS':>24} {'z':>6}")
for name, a, ea, b, eb in rows:
    z = (a - b) / np.hypot(ea, eb)
    worst = max(worst, abs(z))
    print(f"{name:<18} {a:>12.5g} ± {ea:<9.2g} {b:>12.5g} ± {eb:<9.2g} {z:>6.2f}")
print(f"largest |z| = {worst:.2f} (pass: < 3)")
sys.exit(0 if worst < 3 else 1)
