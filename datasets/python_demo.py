#!/usr/bin/python3
"""The demo pipeline in Python with `import grantraj` (the worked example of docs/python.md).

usage: /usr/bin/python3 datasets/python_demo.py [OUT]    (OUT = out/, after datasets/demo.sh)

Reads the demo's trajectory OUT/run.h5, runs unshear, the MSD tensor, velocity statistics,
kinetic theory, the spectrum and Q6 on numpy arrays, prints the results, and checks each
against the CLI's OUT/demo.h5 (the same library code: the same bits).
"""
import math
import os
import sys

import numpy as np

import grantraj

out = sys.argv[1] if len(sys.argv) > 1 else "out"
traj = grantraj.Trajectory(os.path.join(out, "run.h5"))
print(f"grantraj {grantraj.__version__}: {traj.particles} grains, {traj.frames} frames, "
      f"strain {traj.strain[0]:g} .. {traj.strain[-1]:g}")

# Non-affine displacements u and fluctuation velocities dv (grantraj unshear).
un = grantraj.Unshear().compute(
    traj.read("position"), traj.read("image"), traj.edges, traj.origin, traj.strain,
    time=traj.time, velocity=traj.read("velocity"), shear_rate=traj.shear_rate, mass=traj.mass)
u, dv = un.displacement, un.fluctuation_velocity

# The MSD tensor over all origins and D with block errors (grantraj msd-tensor --blocks 5).
msd = grantraj.MSD(blocks=5).compute(u, time=traj.time, shear_rate=traj.nominal_shear_rate)
print(f"D [d^2/tau] over lag strain {msd.fit_strain[0]:g}..{msd.fit_strain[1]:g}:")
for (i, j), name in zip([(0, 0), (1, 1), (2, 2), (0, 2)], ["xx", "yy", "zz", "xz"]):
    print(f"  D_{name} = {msd.D[i, j]:.5g} +- {msd.D_error[i, j]:.2g}")
at = int(np.searchsorted(msd.lag_strain, 2.0))
print(f"  alpha at lag strain {msd.lag_strain[at]:g} (xx yy zz): " + " ".join(f"{a:.3f}" for a in msd.alpha[at]))

# Velocity statistics (grantraj vpdf).
vs = grantraj.VelocityStats().compute(dv, shear_rate=traj.nominal_shear_rate, diameter=traj.mean_diameter)
print(f"T = {vs.T:.5g} +- {vs.T_error:.2g} (d/tau)^2; excess kurtosis x y z: "
      + " ".join(f"{g:.3f}" for g in vs.excess_kurtosis))

# Kinetic theory at the scene's solid fraction, restitution and diameter (ktcompare's
# defaults, read from the trajectory's /parameters/scene).
doc = grantraj.Document(os.path.join(out, "run.h5"))
phi, e_n, d_scene = (doc.read("/parameters/scene/" + k) for k in ["phi", "restitution", "diameter"])
kt = grantraj.KineticTheory(phi, e_n, d_scene).compute(msd.D, msd.D_error, vs.T, vs.T_error, traj.nominal_shear_rate)
print(f"phi {phi:.4f}: g0 {kt.g0:.4g}, D_KT {kt.D_KT:.5g}, xi = D_yy/D_KT = {kt.xi:.4g} +- {kt.xi_error:.2g}")

# The energy spectrum (grantraj spectrum: cells of d/2, trusted up to pi/d).
d = traj.mean_diameter
sp = grantraj.Spectrum(cell=0.5 * d, k_trusted=math.pi / d).compute(traj.edges, traj.origin,
                                                                     traj.read("position"), dv, traj.mass)
top = int(np.argmax(sp.E * sp.trusted))
print(f"spectrum on a {sp.grid} grid: E peaks at k = {sp.k[top]:.3g}/d")

# Q6 of the last frame (grantraj q6).
q6 = grantraj.Steinhardt().compute(traj.edges[-1], traj.origin[-1], traj.read("position", traj.frames - 1)[0])
print(f"last frame: Q6 {q6.Q:.4f} ({q6.Q / q6.Q_random:.2f} x its random level), mean q6 {q6.q_mean:.4f}")

# The CLI's numbers from the same trajectory.
cli = grantraj.Document(os.path.join(out, "demo.h5"))
checks = [(msd.D, "/analysis/diffusion/D"), (msd.D_error, "/analysis/diffusion/D_error"),
          (vs.T, "/analysis/velocity/T"), (kt.xi, "/analysis/kinetic_theory/xi"), (sp.E, "/analysis/spectrum/E")]
same = all(np.array_equal(np.asarray(mine), cli.read(path)) for mine, path in checks)
print("the same bits as the CLI's demo.h5:", "yes" if same else "NO")
sys.exit(0 if same else 1)
