"""Wrong inputs that gave wrong numbers without a word now raise or warn (issue 30).

Each case is built on a synthetic sheared trajectory with a known answer: grains in a
cell of Lx = Ly = Lz = 5 sheared in xz at strain 0.1 a frame, flipping (as LAMMPS's
`flip yes`) when the tilt passes Lx/2, moving affinely plus a small random walk. Each
wrong input is then passed as a user would, and the test checks the refusal or the
warning; each fails without its check (the module used to take them all). Seconds.
"""
import warnings

import numpy as np
import pytest

import grantraj

RNG = np.random.default_rng(30)
T, N, L, DS = 60, 200, 5.0, 0.1  # frames, grains, cell edge, strain per frame


def sheared_run(rate=0.01):
    """Unwrapped positions, wrapped positions, true image flags, edges, strain (unwrapped)."""
    strain = DS * np.arange(T)
    offset = strain * L
    tilt = offset - L * np.round(offset / L)  # flipped into [-L/2, L/2]
    edges = np.zeros((T, 3, 3))
    edges[:, 0, 0] = edges[:, 1, 1] = edges[:, 2, 2] = L
    edges[:, 2, 0] = tilt
    xu, walk = np.zeros((T, N, 3)), np.zeros((T, N, 3))
    xu[0] = RNG.uniform(0, L, (N, 3))
    for k in range(1, T):
        step = RNG.normal(0, 0.05, (N, 3))
        z = xu[k - 1, :, 2] + step[:, 2]
        walk[k] = walk[k - 1] + step
        xu[k] = xu[k - 1] + step
        xu[k, :, 0] += DS * 0.5 * (xu[k - 1, :, 2] + z)  # the affine flow, trapezoid as Unshear integrates it
    s = np.einsum("tnd,tde->tne", xu, np.linalg.inv(edges))
    image = np.floor(s).astype(np.int32)
    x = xu - np.einsum("tnd,tde->tne", image.astype(float), edges)
    time = strain / rate
    return dict(xu=xu, walk=walk, x=x, image=image, edges=edges, strain=strain, time=time, rate=rate)


RUN = sheared_run()


def unshear(**kw):
    a = dict(position=RUN["x"], image=RUN["image"], edges=RUN["edges"], origin=np.zeros((T, 3)),
             strain=RUN["strain"])
    a.update(kw)
    return grantraj.Unshear().compute(**a)


def test_right_inputs_give_the_known_walk():
    # The affine part is integrated as it was made, so u is the walk minus its mean
    # (the drift, unit masses), to rounding of coordinates of a few L.
    u = unshear().displacement
    w = RUN["walk"] - RUN["walk"].mean(axis=1, keepdims=True)
    assert np.max(np.abs(u - w)) < 1e-10


def test_strain_not_unwrapped_across_flips_raises():
    wrapped = RUN["edges"][:, 2, 0] / L  # the tilt over L_z without the flips
    with pytest.raises(grantraj.DataError, match="not unwrapped across box flips"):
        unshear(strain=wrapped)


def test_strain_inconsistent_with_the_tilt_raises():
    with pytest.raises(grantraj.DataError, match="is not the cell's tilt"):
        unshear(strain=RUN["strain"] * 1.5)


def test_edges_as_columns_raise():
    with pytest.raises(grantraj.DataError, match="look like columns"):
        unshear(edges=np.ascontiguousarray(RUN["edges"].transpose(0, 2, 1)))


def test_wrapped_positions_with_zero_image_flags_raise():
    with pytest.raises(grantraj.DataError, match="more than half the cell"):
        unshear(image=np.zeros((T, N, 3), np.int32))


def test_image_flags_rebuilt_by_minimum_image_give_the_same_displacements():
    traj = grantraj.Trajectory.from_arrays(RUN["x"], RUN["edges"], time=RUN["time"])
    assert np.allclose(traj.strain, RUN["strain"], rtol=0, atol=1e-12)  # unwrapped from the tilts
    assert traj.flips[-1] == round(RUN["strain"][-1])  # one flip per strain Lx/Lz = 1
    u = unshear(image=traj.read("image"), strain=traj.strain).displacement
    # The rebuilt flags differ from the true ones by frame 0's (a lattice vector), which
    # the affine integral takes out: the same u to rounding of coordinates ~ 10 L.
    assert np.max(np.abs(u - unshear().displacement)) < 1e-10


def test_rebuild_refuses_frames_too_far_apart():
    with pytest.raises(grantraj.DataError, match="too far apart"):
        grantraj.Trajectory.from_arrays(RUN["x"][::1] + RNG.uniform(0, 2.0, (T, N, 3)), RUN["edges"], time=RUN["time"])


def test_strain_history_counts_flips_by_lx_over_lz():
    # Lx = 2 Lz: a flip moves the tilt by Lx, the strain by Lx/Lz = 2 (not 1).
    e = np.zeros((4, 3, 3))
    e[:, 0, 0], e[:, 1, 1], e[:, 2, 2] = 10.0, 5.0, 5.0
    offset = np.array([4.0, 8.0, 12.5, 14.0])  # steps under half a flip
    e[:, 2, 0] = offset - 10.0 * np.round(offset / 10.0)
    assert np.allclose(grantraj.strain_history(e), offset / 5.0, rtol=0, atol=1e-14)


def test_shear_rate_off_by_2_or_20_warns():
    v = np.zeros((T, N, 3))
    v[:, :, 0] = RUN["rate"] * RUN["x"][:, :, 2]  # the imposed profile, about zlo = 0
    v = v + RNG.normal(0, 1e-4, v.shape)
    for factor in (2.0, 20.0):
        with pytest.warns(grantraj.GrantrajWarning, match="the imposed shear rate"):
            unshear(velocity=v, shear_rate=factor * RUN["rate"])  # a number: every frame's
    with warnings.catch_warnings():
        warnings.simplefilter("error", grantraj.GrantrajWarning)
        assert unshear(velocity=v, shear_rate=RUN["rate"]).slope_over_shear_rate == pytest.approx(1.0, abs=0.02)


def test_msd_takes_a_rate_array_and_errors_are_one_line():
    u = unshear().displacement
    rates = np.full(T, RUN["rate"])
    a = grantraj.MSD(blocks=2).compute(u, time=RUN["time"], shear_rate=rates, fit_strain=(0.5, 1.0))
    b = grantraj.MSD(blocks=2).compute(u, time=RUN["time"], shear_rate=RUN["rate"], fit_strain=(0.5, 1.0))
    assert np.array_equal(a.D, b.D)
    for bad, match in [("fast", "shear_rate: expected a number or"), (np.ones(T + 1), r"shear_rate: expected .* \(60,\)")]:
        with pytest.raises(ValueError, match=match) as e:
            grantraj.MSD(blocks=2).compute(u, time=RUN["time"], shear_rate=bad)
        assert "\n" not in str(e.value) and len(str(e.value)) < 200
    with pytest.raises(ValueError, match="shear_rate is 0: pass shear_rate="):
        grantraj.MSD(blocks=2).compute(u, time=RUN["time"])


def test_float32_is_converted():
    u = unshear().displacement
    u32 = u.astype(np.float32)
    a = grantraj.MSD(blocks=2).compute(u32, time=RUN["time"], shear_rate=RUN["rate"], fit_strain=(0.5, 1.0))
    b = grantraj.MSD(blocks=2).compute(u32.astype(np.float64), time=RUN["time"], shear_rate=RUN["rate"],
                                       fit_strain=(0.5, 1.0))
    assert np.array_equal(a.D, b.D)
    x = unshear(position=RUN["x"].astype(np.float32)).displacement
    assert np.max(np.abs(x - unshear().displacement)) < 1e-5  # float32 positions of size 5: 5e-7 each


def test_mdanalysis_box_via_edges_from_dimensions():
    a, b, c, xy, xz, yz = 5.0, 6.0, 7.0, 0.5, 1.5, -0.7
    e = np.array([[a, 0, 0], [xy, b, 0], [xz, yz, c]])
    lens = np.linalg.norm(e, axis=1)
    ang = lambda p, q: np.degrees(np.arccos(e[p] @ e[q] / (lens[p] * lens[q])))
    dims = np.array([*lens, ang(1, 2), ang(0, 2), ang(0, 1)])
    assert np.allclose(grantraj.edges_from_dimensions(dims), e, rtol=0, atol=1e-12)
    ortho = grantraj.edges_from_dimensions(np.array([[5, 6, 7, 90, 90, 90]], np.float32))
    assert np.array_equal(ortho[0], np.diag([5.0, 6.0, 7.0]))  # right angles exact
    with pytest.raises(ValueError, match="edges_from_dimensions"):
        grantraj.Trajectory.from_arrays(RUN["x"], np.tile(dims, (T, 1)), time=RUN["time"])


def test_frame_interval_given_as_the_md_time_step_says_so():
    u = unshear().displacement
    with pytest.raises(grantraj.DataError, match="MD time step"):
        grantraj.MSD(blocks=2).compute(u, dt=0.02, shear_rate=RUN["rate"])  # frames are 10 time units apart


def test_default_window_is_lag_strain_1_to_2_whatever_the_blocks():
    # A walk of 1700 frames at lag strain 0.01 a frame: the window 1..2 is frames 100..200,
    # inside blocks of 850, 566 and 212 frames; the rate as a [T] array, as Trajectory gives it.
    u = np.cumsum(RNG.normal(0, 1.0, (1700, 30, 3)), axis=0)
    rates = np.full(1700, 0.01)
    ds = [grantraj.MSD(blocks=b).compute(u, dt=1.0, shear_rate=rates) for b in (2, 3)]
    ds.append(grantraj.MSD().compute(u, dt=1.0, shear_rate=rates))  # the default blocks, 8
    assert all(m.fit_lags == (100, 200) for m in ds)
    assert np.array_equal(ds[0].D, ds[1].D) and np.array_equal(ds[0].D, ds[2].D)
    with pytest.raises(grantraj.DataError, match="fewer blocks"):
        grantraj.MSD(blocks=16).compute(u, dt=1.0, shear_rate=rates)  # blocks of 106 frames


def test_every_public_property_has_a_docstring_with_its_unit():
    missing = [f"{c.__name__}.{a}" for c in vars(grantraj).values() if isinstance(c, type)
               for a, p in vars(c).items() if isinstance(p, property) and "(" not in (p.__doc__ or "")]
    assert not missing, missing


def test_shear_rate_is_a_number_or_an_array_everywhere():
    dv = RNG.normal(0, 1e-3, (T, N, 3))
    rates = np.full(T, RUN["rate"])
    a = grantraj.VelocityStats().compute(dv, shear_rate=rates, diameter=1.0)
    b = grantraj.VelocityStats().compute(dv, shear_rate=RUN["rate"], diameter=1.0)
    assert np.array_equal(a.variance_over_shear_scale, b.variance_over_shear_scale)
    kt = [grantraj.KineticTheory(phi=0.55, restitution=0.7).compute(np.eye(3) * 5e-4, np.zeros((3, 3)), 1e-5, 0.0, r)
          for r in (rates, RUN["rate"], np.float32(RUN["rate"]))]
    assert kt[0].empirical_ratio == kt[1].empirical_ratio
    assert kt[2].empirical_ratio == pytest.approx(kt[1].empirical_ratio, rel=1e-7)  # float32's rounding
