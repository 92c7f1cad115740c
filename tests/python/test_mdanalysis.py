"""From MDAnalysis to grantraj: Trajectory.from_mdanalysis against the import-lammps route.

The test dump is datasets/lammps/sheared_box/dump.sheared.gz (362 grains, 101 frames,
fix deform xz ... remap v flip yes: 5 flips), its ITEM: UNITS and TIME dropped
(MDAnalysis 2.4's reader expects ITEM: TIMESTEP first). MDAnalysis hands out float32
positions, velocities and box (its [a, b, c, alpha, beta, gamma]); to compare the two
routes on the same numbers, the dump is rewritten with exactly those float32 values
(and the box they give), so both routes read the same input and any difference is the
adapter's: image flags rebuilt by minimum image (MDAnalysis drops the dump's), the
strain unwrapped from the tilts, times from steps x dt. Then D, T and the variances
agree to 1e-8 relative: T and the variances to 2e-16, D to 1.1e-9 (the rebuilt flags
differ from the dump's by frame 0's lattice vector, so coordinates of other sizes are
rounded). On the dump as LAMMPS wrote it, MDAnalysis's float32 cell alone moves D, T
and the variances by 2e-8 to 6e-8 relative (the strain is off by ~2e-7 a frame).

Run by CTest with PYTHONPATH at the build's python/, GRANTRAJ the CLI and
GRANTRAJ_SOURCE the source tree; skipped where MDAnalysis is missing. Seconds.
"""
import gzip
import os
import subprocess
import warnings

import h5py
import numpy as np
import pytest

import grantraj

mda = pytest.importorskip("MDAnalysis")
CLI = os.environ["GRANTRAJ"]
SRC = os.environ["GRANTRAJ_SOURCE"]
DUMP = os.path.join(SRC, "datasets", "lammps", "sheared_box", "dump.sheared.gz")
DT = 0.02  # the deck's time step (datasets/lammps/sheared_box/README.md)
REL = 1e-8  # the bound; the routes differ only by summation order here


def cli(*args):
    p = subprocess.run([CLI, *args], capture_output=True, text=True)
    assert p.returncode == 0, f"{args}: {p.stderr}"


def frames_of(path):
    """[(step, box lines, header line, atom rows as str)] of a text dump, ITEM: UNITS/TIME dropped."""
    with gzip.open(path, "rt") as f:
        lines = f.read().splitlines()
    out, i = [], 0
    while i < len(lines):
        if lines[i] in ("ITEM: UNITS", "ITEM: TIME"):
            i += 2
            continue
        assert lines[i] == "ITEM: TIMESTEP"
        n = int(lines[i + 3])
        out.append((int(lines[i + 1]), lines[i + 4:i + 8], lines[i + 8:i + 9 + n]))
        i += 9 + n
    return out


def write_dump(path, frames, boxes=None, atoms=None):
    with open(path, "w") as f:
        for k, (step, box, rows) in enumerate(frames):
            f.write(f"ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ATOMS\n{len(rows) - 1}\n")
            f.write("\n".join(box if boxes is None else boxes[k]) + "\n")
            f.write("\n".join(rows if atoms is None else atoms[k]) + "\n")


def universe(path):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # MDAnalysis guesses masses from the LAMMPS types
        return mda.Universe(path, topology_format="LAMMPSDUMP", format="LAMMPSDUMP")


def float32_exact(path_in, path_out, frames):
    """The dump with MDAnalysis's float32 values: positions, velocities and the cell."""
    u = universe(path_in)
    boxes, atoms = [], []
    for k, ts in enumerate(u.trajectory):
        e = grantraj.edges_from_dimensions(np.asarray(ts.dimensions, dtype=np.float64))
        lx, ly, lz, xy, xz, yz = e[0, 0], e[1, 1], e[2, 2], e[1, 0], e[2, 0], e[2, 1]
        lo = (min(0, xy, xz, xy + xz), min(0, yz))
        hi = (max(0, xy, xz, xy + xz), max(0, yz))
        boxes.append([frames[k][1][0], f"{lo[0]!r} {lx + hi[0]!r} {xy!r}", f"{lo[1]!r} {ly + hi[1]!r} {xz!r}",
                      f"0.0 {lz!r} {yz!r}"])
        rows = [r.split() for r in frames[k][2][1:]]
        order = np.argsort([int(r[0]) for r in rows])
        x, v = ts.positions.astype(np.float64), ts.velocities.astype(np.float64)
        atoms.append([frames[k][2][0]] + [
            " ".join(rows[j][:2] + [repr(c) for c in x[a]] + rows[j][5:8] + [repr(c) for c in v[a]] + rows[j][11:])
            for a, j in enumerate(order)])
    write_dump(path_out, frames, boxes, atoms)


@pytest.fixture(scope="module")
def dumps(tmp_path_factory):
    d = tmp_path_factory.mktemp("mda")
    frames = frames_of(DUMP)
    plain, exact = str(d / "plain.dump"), str(d / "exact.dump")
    write_dump(plain, frames)
    float32_exact(plain, exact, frames)
    mass = np.array([float(r.split()[-1]) for r in frames[0][2][1:]])[np.argsort([int(r.split()[0]) for r in frames[0][2][1:]])]
    diameter = np.array([float(r.split()[-2]) for r in frames[0][2][1:]])[np.argsort([int(r.split()[0]) for r in frames[0][2][1:]])]
    return dict(plain=plain, exact=exact, dir=d, mass=mass, diameter=diameter)


def cli_route(d, dump, name):
    h = {k: str(d / f"{name}_{k}.h5") for k in ["imp", "u", "v", "m"]}
    cli("import-lammps", "-q", "--dt", str(DT), dump, "-o", h["imp"])
    cli("unshear", "-q", h["imp"], "-o", h["u"])
    cli("vpdf", "-q", h["u"], "-o", h["v"])
    cli("msd-tensor", "-q", h["v"], "--blocks", "2", "-o", h["m"])
    with h5py.File(h["m"]) as f:
        return h, {k: f["analysis/diffusion/" + k][()] for k in ["D", "D_error"]} | {
            k: f["analysis/velocity/" + k][()] for k in ["T", "T_error", "variance", "variance_error"]}


@pytest.fixture(scope="module")
def exact(dumps):
    """The import-lammps route on the float32-exact dump: its files and numbers."""
    return cli_route(dumps["dir"], dumps["exact"], "exact")


def module_route(traj):
    un = grantraj.Unshear().compute(traj.read("position"), traj.read("image"), traj.edges, traj.origin, traj.strain,
                                    time=traj.time, velocity=traj.read("velocity"), shear_rate=traj.shear_rate,
                                    mass=traj.mass)
    m = grantraj.MSD(blocks=2).compute(un.displacement, time=traj.time, shear_rate=traj.nominal_shear_rate)
    v = grantraj.VelocityStats().compute(un.fluctuation_velocity)
    return dict(D=m.D, D_error=m.D_error, T=v.T, T_error=v.T_error, variance=v.variance, variance_error=v.variance_error)


def relative(a, b):
    a, b = np.asarray(a), np.asarray(b)
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


def test_mdanalysis_route_gives_the_import_lammps_numbers(dumps, exact):
    ref = exact[1]
    traj = grantraj.Trajectory.from_mdanalysis(universe(dumps["exact"]), dt=DT, mass=dumps["mass"],
                                               diameter=dumps["diameter"])
    assert traj.frames == 101 and traj.particles == 362
    assert traj.flips[-1] != 0  # the box flipped: the strain was unwrapped
    got = module_route(traj)
    print("float32-exact dump, relative differences:", {k: f"{relative(got[k], ref[k]):.2g}" for k in ref})
    for k in ["D", "T", "variance"]:
        assert relative(got[k], ref[k]) < REL, f"{k}: {got[k]} against {ref[k]}"
    # The errors are differences of block values, so their relative rounding is larger.
    for k in ["D_error", "T_error", "variance_error"]:
        assert relative(got[k], ref[k]) < 1e-6, f"{k}: {got[k]} against {ref[k]}"


def test_float32_box_moves_d_little(dumps):
    # The dump as LAMMPS wrote it (%.17g) through MDAnalysis's float32 cell: the strain
    # is off by ~2e-7 a frame, which moves D, T and the variances by 2e-8..6e-8
    # relative (measured); 1e-6 leaves room. The fit window is the same in frames
    # (20..40) when the rate is the one imposed.
    ref = cli_route(dumps["dir"], dumps["plain"], "plain")[1]
    traj = grantraj.Trajectory.from_mdanalysis(universe(dumps["plain"]), dt=DT, mass=dumps["mass"],
                                               shear_rate=1e-3)
    got = module_route(traj)
    print("dump as written, relative differences:", {k: f"{relative(got[k], ref[k]):.2g}" for k in ref})
    for k in ["D", "T", "variance"]:
        assert relative(got[k], ref[k]) < 1e-6, k


def test_msd_takes_the_trajectory_rates_and_the_default_window_is_fixed(dumps):
    traj = grantraj.Trajectory.from_mdanalysis(universe(dumps["exact"]), dt=DT, mass=dumps["mass"])
    u = grantraj.Unshear().compute(traj.read("position"), traj.read("image"), traj.edges, traj.origin, traj.strain,
                                   mass=traj.mass).displacement
    m = grantraj.MSD(blocks=2).compute(u, time=traj.time, shear_rate=traj.shear_rate)  # a [T] array
    assert m.fit_strain[0] == pytest.approx(1.0, abs=0.05) and m.fit_strain[1] == pytest.approx(2.0, abs=0.05)
    # A rate from MDAnalysis's float32 cell is ~1e-7 off the imposed one: the same window.
    assert grantraj.MSD(blocks=2).compute(u, time=traj.time, shear_rate=1e-3).fit_lags == m.fit_lags == (20, 40)


def test_default_window_is_the_clis(exact):
    # msd-tensor's default window (no --fit-strain) against MSD's on the same u: the same bits.
    h = exact[0]
    traj = grantraj.Trajectory(h["u"])
    m = grantraj.MSD(blocks=2).compute(traj.read("nonaffine_displacement"), time=traj.time,
                                       shear_rate=traj.nominal_shear_rate)
    with h5py.File(h["m"]) as f:
        assert np.array_equal(m.D, f["analysis/diffusion/D"][()])
        assert np.array_equal(m.fit_strain, f["analysis/diffusion/fit_strain"][()])
    # Lag strain 1..2 at the rate fitted to the float32 cell (~1e-8 off the imposed 1e-3).
    assert m.fit_strain[0] == pytest.approx(1.0, rel=1e-6) and m.fit_strain[1] == pytest.approx(2.0, rel=1e-6)
