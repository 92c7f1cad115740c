"""The Python module `grantraj` against the CLI on the same input.

The module calls the same library code as the tools, so every number must be the CLI's
bit for bit; where a path differs (the direct MSD against the FFT), to 1e-10 relative.
Bad arrays give ValueError, data errors grantraj.DataError, and 10^4 calls leave
reference counts and memory as they were.

Run by CTest as `python3 -m pytest tests/python/test_module.py` with PYTHONPATH at the
build's python/ and GRANTRAJ the CLI (tests/CMakeLists.txt).
"""
import gc
import math
import os
import re
import subprocess
import sys
import time

import h5py
import numpy as np
import pytest

import grantraj

CLI = os.environ["GRANTRAJ"]
SRC = os.environ["GRANTRAJ_SOURCE"]
FIT = (0.2, 0.45)  # lag strain: blocks of strain 1 (161 frames, 4 blocks)


def cli(*args):
    p = subprocess.run([CLI, *args], capture_output=True, text=True)
    assert p.returncode == 0, f"{args}: {p.stderr}"


@pytest.fixture(scope="session")
def run(tmp_path_factory):
    """152 grains, strain 0.4 + 4, a frame every strain 0.025: 161 frames, then the CLI chain."""
    d = tmp_path_factory.mktemp("pipeline")
    p = {k: str(d / f"{k}.h5") for k in ["run", "u", "v", "m", "k", "s", "l", "q", "herm", "meas", "direct"]}
    cli("generate", os.path.join(SRC, "datasets", "scenes", "demo.toml"), "-q", "--set", "box.L=5.2",
        "--set", "run.prep_strain=0.4", "--set", "run.prod_strain=4", "-o", p["run"])
    cli("unshear", "-q", p["run"], "-o", p["u"])
    cli("unshear", "-q", p["run"], "--quadrature", "hermite", "-o", p["herm"])
    cli("unshear", "-q", p["run"], "--mean-flow", "measured", "--slabs", "3", "-o", p["meas"])
    cli("vpdf", "-q", p["u"], "--blocks", "5", "-o", p["v"])
    cli("msd-tensor", "-q", p["v"], "--blocks", "4", "--fit-strain", "0.2,0.45", "-o", p["m"])
    cli("msd-tensor", "-q", p["u"], "--blocks", "4", "--fit-strain", "0.2,0.45", "--direct", "-o", p["direct"])
    cli("ktcompare", "-q", p["m"], "-o", p["k"])
    cli("spectrum", "-q", p["k"], "-o", p["s"])
    cli("integral-length", "-q", p["s"], "-o", p["l"])
    cli("q6", "-q", p["l"], "--every", "40", "-o", p["q"])
    return p


@pytest.fixture(scope="session")
def traj(run):
    return grantraj.Trajectory(run["u"])


def h5(path, name):
    with h5py.File(path) as f:
        return f[name][()]


def same(a, b):
    """Bit for bit (NaN where NaN)."""
    a, b = np.asarray(a), np.asarray(b)
    return a.shape == b.shape and a.dtype == b.dtype and a.tobytes() == b.tobytes()


def test_version():
    cmake = open(os.path.join(SRC, "CMakeLists.txt")).read()
    assert grantraj.__version__ == re.search(r"project\(grantraj VERSION ([0-9.]+)", cmake).group(1)
    assert re.fullmatch(r"[0-9a-f]{12}(-dirty)?|unknown", grantraj.revision)


def test_trajectory_arrays_are_the_files(run, traj):
    f = run["u"]
    assert (traj.frames, traj.particles) == (161, h5(f, "particles/all/id").shape[0])
    assert same(traj.read("position"), h5(f, "particles/all/position/value"))
    assert same(traj.read("image"), h5(f, "particles/all/image/value"))
    assert same(traj.read("velocity", 10, 100, 7), h5(f, "particles/all/velocity/value")[10:100:7])
    assert same(traj.edges, h5(f, "particles/all/box/edges/value"))
    assert same(traj.strain, h5(f, "particles/all/lees_edwards/strain/value"))
    assert same(traj.time, h5(f, "particles/all/position/time"))
    assert traj.nominal_shear_rate == 0.005 and np.all(traj.shear_rate == 0.005)
    assert traj.unit("position") == "d"


def test_document_reads_through_links(run):
    d = grantraj.Document(run["q"])  # carries all earlier stages by external links
    assert same(d.read("/analysis/diffusion/D"), h5(run["m"], "analysis/diffusion/D"))
    kt = d.analysis("kinetic_theory")
    assert kt["g0_model"] == "torquato" and isinstance(kt["xi"], np.float64)
    assert d.attrs("/analysis/msd")["method"] == "fft"
    assert "/particles/all/nonaffine_displacement/value" in d.datasets()
    assert same(d.observable("coordination"), h5(run["run"], "observables/coordination/value"))
    assert d.unit("/analysis/diffusion/D") == "d^2/tau"


def unshear_args(traj):
    return dict(position=traj.read("position"), image=traj.read("image"), edges=traj.edges,
                origin=traj.origin, strain=traj.strain, time=traj.time, velocity=traj.read("velocity"),
                shear_rate=traj.shear_rate, mass=traj.mass)


@pytest.mark.parametrize("key,kw", [("u", {}), ("herm", {"quadrature": "hermite"}),
                                    ("meas", {"mean_flow": "measured", "slabs": 3})])
def test_unshear_is_the_cli(run, traj, key, kw):
    u = grantraj.Unshear(**kw).compute(**unshear_args(traj))
    f = run[key]
    assert same(u.displacement, h5(f, "particles/all/nonaffine_displacement/value"))
    assert same(u.fluctuation_velocity, h5(f, "particles/all/fluctuation_velocity/value"))
    assert same(u.drift, h5(f, "analysis/unshear/drift"))
    assert same(u.z0, h5(f, "analysis/unshear/z0"))
    assert same(u.profile_slope, h5(f, "analysis/unshear/velocity_profile_slope"))


@pytest.mark.parametrize("method,key", [("fft", "m"), ("direct", "direct")])
def test_msd_is_the_cli(run, traj, method, key):
    u = traj.read("nonaffine_displacement")
    m = grantraj.MSD(blocks=4, method=method).compute(u, time=traj.time, shear_rate=traj.nominal_shear_rate,
                                                       fit_strain=FIT)
    f = run[key]
    for mine, theirs in [(m.msd, "msd/value"), (m.alpha, "msd/alpha"), (m.lag_time, "msd/lag_time"),
                         (m.lag_strain, "msd/lag_strain"), (m.D, "diffusion/D"), (m.D_error, "diffusion/D_error"),
                         (m.eigenvalues, "diffusion/eigenvalues"), (m.eigenvectors, "diffusion/eigenvectors"),
                         (m.fit_strain, "diffusion/fit_strain"), (m.fit_time, "diffusion/fit_time")]:
        assert same(mine, h5(f, "analysis/" + theirs)), theirs
    assert m.anisotropy == h5(f, "analysis/diffusion/anisotropy")
    assert m.blocks == 4 and m.block_msd.shape == (4, 40, 3, 3)
    # The same D from dt instead of time, and the direct sum within FFT round-off.
    assert same(grantraj.MSD(blocks=4).compute(u, dt=m.frame_interval, shear_rate=0.005, fit_strain=FIT).D,
                h5(run["m"], "analysis/diffusion/D"))
    if method == "direct":
        fft = h5(run["m"], "analysis/msd/value")
        assert np.abs(m.msd - fft).max() <= 1e-10 * np.abs(fft).max()


def test_velocity_stats_are_the_cli(run, traj):
    f, g = run["v"], "analysis/velocity/"
    v = grantraj.VelocityStats(blocks=5).compute(traj.read("fluctuation_velocity"), shear_rate=h5(f, g + "shear_rate"),
                                                 diameter=h5(f, g + "mean_diameter"))
    for name in ["mean", "variance", "variance_error", "excess_kurtosis", "excess_kurtosis_error", "tail_slope",
                 "tail_slope_error", "variance_over_shear_scale"]:
        assert same(getattr(v, name), h5(f, g + name)), name
    assert v.T == h5(f, g + "T") and v.T_error == h5(f, g + "T_error")
    assert v.n_samples == h5(f, g + "n_samples") and same(v.n_tail.astype(np.int64), h5(f, g + "n_tail"))
    for pdf, grp in [(v.pdf, "pdf/"), (v.pdf_log, "pdf_log/")]:
        for name, arr in pdf.items():
            assert same(arr, h5(f, g + grp + name)), grp + name


def test_kinetic_theory_is_the_cli(run):
    f, g = run["k"], "analysis/kinetic_theory/"
    k = grantraj.KineticTheory(h5(f, g + "phi"), h5(f, g + "restitution"), h5(f, g + "diameter")).compute(
        h5(f, "analysis/diffusion/D"), h5(f, "analysis/diffusion/D_error"), h5(f, "analysis/velocity/T"),
        h5(f, "analysis/velocity/T_error"), h5(f, g + "shear_rate"))
    for name in ["g0", "D_KT", "D_KT_error", "xi", "xi_error", "empirical_ratio", "empirical_ratio_error"]:
        assert getattr(k, name) == h5(f, g + name), name
    for name in ["D_over_shear_scale", "D_over_shear_scale_error", "D_over_temperature_scale"]:
        assert same(getattr(k, name), h5(f, g + name)), name
    assert grantraj.g0(h5(f, g + "phi")) == k.g0
    # Carnahan-Starling at phi = 0.3: (1 - phi/2) / (1 - phi)^3.
    assert grantraj.g0(0.3, "carnahan-starling") == pytest.approx(0.85 / 0.7 ** 3, rel=1e-15)
    assert grantraj.kt_diffusivity(0.3, 1.0, 4.0, 2.0, "carnahan-starling") == pytest.approx(
        math.sqrt(math.pi) / 16 * 2 / (0.3 * 0.85 / 0.7 ** 3) * 2, rel=1e-15)


def field_args(traj):
    return dict(edges=traj.edges, origin=traj.origin, position=traj.read("position"),
                dv=traj.read("fluctuation_velocity"), mass=traj.mass)


def test_spectrum_is_the_cli(run, traj):
    f, g = run["s"], "analysis/spectrum/"
    d = traj.mean_diameter
    # threads=1 against the CLI's two: the deposition gives the same bits on any count.
    s = grantraj.Spectrum(cell=0.5 * d, k_trusted=math.pi / d, threads=1).compute(**field_args(traj))
    assert same(np.array(s.grid, dtype=np.int64), h5(f, g + "grid"))
    for name in ["k", "k_mean", "n_modes", "E", "E_error", "E_component", "E_normalised", "E_raw", "shot_noise",
                 "trusted"]:
        assert same(getattr(s, name), h5(f, g + name)), name
    assert s.energy_spectrum == h5(f, g + "energy_spectrum")


def test_integral_length_is_the_cli(run, traj):
    f, g = run["l"], "analysis/integral_length/"
    il = grantraj.IntegralLength(cell=traj.mean_diameter, threads=1).compute(**field_args(traj))
    for name in ["r", "correlation", "coefficient", "length", "length_error", "crossing", "white_noise_length",
                 "r_max"]:
        assert same(getattr(il, name), h5(f, g + name)), name
    assert il.isotropic == h5(f, g + "isotropic")


def test_steinhardt_is_the_cli(run, traj):
    f, g = run["q"], "analysis/q6/"
    x = traj.read("position")
    for i, k in enumerate(h5(f, g + "frame")):
        s = grantraj.Steinhardt().compute(traj.edges[k], traj.origin[k], x[k])
        assert s.Q == h5(f, g + "Q6")[i] and s.q_mean == h5(f, g + "q6_mean")[i]
        assert s.Q_random == h5(f, g + "Q6_random")[i] and s.bonds_mean == h5(f, g + "n_bonds_mean")[i]
        assert s.q.shape == (traj.particles,) and np.all(s.bonds == 12)
        one = grantraj.Steinhardt(threads=1).compute(traj.edges[k], traj.origin[k], x[k])
        assert same(one.q, s.q) and one.Q == s.Q  # the same bits on one thread


def test_fcc_q6():
    # 4x4x4 fcc cells (256 sites): every q6 and Q6 is the fcc value 0.57452 (12 nn).
    base = np.array([[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]])
    cells = np.array([[i, j, k] for i in range(4) for j in range(4) for k in range(4)], dtype=float)
    x = np.ascontiguousarray((cells[:, None, :] + base[None]).reshape(-1, 3))
    s = grantraj.Steinhardt().compute(np.eye(3) * 4, np.zeros(3), x)
    assert np.allclose(s.q, 0.57452, atol=5e-6) and s.Q == pytest.approx(0.57452, abs=5e-6)


def test_results_are_read_only_views():
    u = np.cumsum(np.random.default_rng(1).normal(size=(64, 8, 3)), axis=0)
    m = grantraj.MSD(blocks=2).compute(u, dt=1.0, fit_time=(2, 10))
    with pytest.raises(ValueError):
        m.msd[0, 0, 0] = 1
    view, kept = m.msd, m.msd.copy()
    del m
    gc.collect()
    assert same(view, kept)  # the view keeps its owner alive


def test_gil_is_released_while_computing():
    # The direct O(T^2) MSD of 600 frames takes ~0.1 s; a thread holding the GIL that long
    # would stop this loop until it ended.
    import threading
    u = np.cumsum(np.random.default_rng(3).normal(size=(600, 60, 3)), axis=0)
    done = []
    worker = threading.Thread(target=lambda: done.append(
        grantraj.MSD(blocks=2, method="direct", threads=1).compute(u, dt=1.0, fit_time=(2, 20))))
    spins = 0
    worker.start()
    while worker.is_alive():
        spins += 1
        time.sleep(0.001)
    worker.join()
    assert done and spins >= 10, f"{spins} turns of the main thread while the MSD ran"


GOOD = np.zeros((8, 4, 3))


@pytest.mark.parametrize("bad,message", [
    (np.zeros((8, 4, 2)), "expected shape"),
    (np.where(np.arange(96).reshape(8, 4, 3) == 50, np.nan, 0.0), "element 50"),
    ([[0.0, 0.0, 0.0]], "expected shape"),
    ("u", "expected an array of float64"),
])
def test_bad_arrays_raise_value_error(bad, message):
    with pytest.raises(ValueError, match=message):
        grantraj.MSD(blocks=2).compute(bad, dt=1.0, fit_time=(1, 2))
    with pytest.raises(ValueError, match=message):
        grantraj.VelocityStats().compute(bad)


def test_other_dtypes_and_layouts_are_converted():
    # float32 (MDAnalysis's), a transposed view, a list: converted (a copy), same numbers.
    u = np.cumsum(np.random.default_rng(4).normal(size=(32, 6, 3)), axis=0)
    ref = grantraj.MSD(blocks=2).compute(u, dt=1.0, fit_time=(2, 8)).D
    for same_u in (np.asfortranarray(u), u.tolist()):
        assert np.array_equal(grantraj.MSD(blocks=2).compute(same_u, dt=1.0, fit_time=(2, 8)).D, ref)
    d32 = grantraj.MSD(blocks=2).compute(u.astype(np.float32), dt=1.0, fit_time=(2, 8)).D
    assert np.array_equal(d32, grantraj.MSD(blocks=2).compute(u.astype(np.float32).astype(np.float64), dt=1.0,
                                                               fit_time=(2, 8)).D)


def test_bad_arguments_and_data(run):
    with pytest.raises(ValueError, match="quadrature"):
        grantraj.Unshear(quadrature="simpson")
    with pytest.raises(ValueError, match="exactly one of dt"):
        grantraj.MSD().compute(GOOD)
    with pytest.raises(ValueError, match="in lag time"):
        grantraj.MSD(blocks=2).compute(GOOD, dt=1.0)  # unsheared and no fit_time
    with pytest.raises(grantraj.DataError, match="does not fit in a block") as e:
        grantraj.MSD(blocks=2).compute(GOOD, dt=1.0, fit_time=(1, 9))
    assert e.value.what.startswith("the diffusive window")
    with pytest.raises(grantraj.DataError, match="not evenly spaced"):
        grantraj.MSD(blocks=2).compute(GOOD, time=np.array([0, 1, 2, 3, 4, 5, 6, 8.0]), fit_time=(1, 2))
    with pytest.raises(ValueError, match="phi"):
        grantraj.g0(0.7)
    with pytest.raises(grantraj.DataError) as e:
        grantraj.Document("/nonexistent/run.h5")
    assert "/nonexistent/run.h5" in str(e.value)
    with pytest.raises(grantraj.DataError, match="no such element"):
        grantraj.Trajectory(run["u"]).read("no_such_element")
    with pytest.raises(grantraj.DataError, match="missing dataset"):
        grantraj.Document(run["u"]).read("/analysis/diffusion/D")


def rss_kib():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") // 1024


def test_refcounts_and_memory_stable_over_many_calls(traj):
    u = np.cumsum(np.random.default_rng(2).normal(size=(32, 6, 3)), axis=0)
    x = traj.read("position")[0]
    edges, origin = traj.edges[0], traj.origin[0]

    def calls():  # five calls into the module, one of them refused
        m = grantraj.MSD(blocks=2, threads=1).compute(u, dt=0.5, fit_time=(1, 4))
        m.D, m.msd, m.alpha
        grantraj.VelocityStats(blocks=2).compute(u).pdf
        grantraj.Steinhardt().compute(edges, origin, x).q
        try:
            grantraj.MSD().compute(u[:, :, :2], dt=1.0)
        except ValueError:
            pass

    refs = [sys.getrefcount(a) for a in (u, x, edges, origin)]
    for _ in range(200):
        calls()
    gc.collect()
    before = rss_kib()
    for _ in range(2000):
        calls()
    gc.collect()
    grown = rss_kib() - before
    assert [sys.getrefcount(a) for a in (u, x, edges, origin)] == refs
    assert grown < 2048, f"resident memory grew by {grown} KiB over 10^4 calls"
