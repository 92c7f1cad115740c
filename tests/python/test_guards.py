"""The CLI's guard rails in the Python module: each library warning reaches Python's
`warnings` as grantraj.GrantrajWarning (not stderr), from the same checks the tools run:
Unshear (unshear's profile-slope check), MSD (msd-tensor's advective / saturating window
check), KineticTheory (ktcompare's empirical-ratio check). Each on synthetic arrays built
to trigger it, and on arrays built not to (no warning at all). Seconds.
"""
import warnings

import numpy as np
import pytest

import grantraj

RNG = np.random.default_rng(7)
T, N, L = 60, 400, 10.0


def no_warning(fn):
    """fn() under warnings turned errors: any GrantrajWarning fails the test."""
    with warnings.catch_warnings():
        warnings.simplefilter("error", grantraj.GrantrajWarning)
        return fn()


def box_frames(rate_true):
    """N grains at rest in an orthogonal L^3 box, v_x = rate_true (z - L/2) + unit noise.
    (Fixed positions: Unshear refuses grains that jump by half the cell between frames.)"""
    x = np.ascontiguousarray(np.broadcast_to(RNG.uniform(0, L, (N, 3)), (T, N, 3)))
    v = RNG.normal(0, 1.0, (T, N, 3))
    v[:, :, 0] += rate_true * (x[:, :, 2] - L / 2)
    img = np.zeros((T, N, 3), np.int32)
    edges = np.ascontiguousarray(np.broadcast_to(np.eye(3) * L, (T, 3, 3)))
    origin = np.zeros((T, 3))
    return dict(position=x, image=img, edges=edges, origin=origin, velocity=np.ascontiguousarray(v))


def unshear(frames, rate):
    return grantraj.Unshear().compute(strain=np.zeros(T), shear_rate=np.full(T, float(rate)), **frames)


def test_unshear_wall_driven_flow_in_an_untilted_box_warns():
    # Slope 1 across L = 10: a mean flow of 10 against fluctuations of 1, and rate 0.
    f = box_frames(1.0)
    with pytest.warns(grantraj.GrantrajWarning, match="the box imposes none") as rec:
        u = unshear(f, 0.0)
    assert len(rec) == 1 and np.isinf(u.slope_over_shear_rate)
    # The measured slope (least squares of 24000 noisy values per frame) is 1 to ~1 %.
    assert abs(np.mean(u.profile_slope) - 1.0) < 0.02


def test_unshear_slope_far_from_the_imposed_rate_warns():
    with pytest.warns(grantraj.GrantrajWarning, match=r"slope is 0\.\d+ x the imposed shear rate") as rec:
        u = unshear(box_frames(1.0), 2.0)
    assert len(rec) == 1 and abs(u.slope_over_shear_rate - 0.5) < 0.01


def test_unshear_matching_rate_and_no_flow_are_silent():
    u = no_warning(lambda: unshear(box_frames(1.0), 1.0))
    assert abs(u.slope_over_shear_rate - 1.0) < 0.02   # inside the guard's 20 %
    u = no_warning(lambda: unshear(box_frames(0.0), 0.0))  # no flow, no rate: nothing to say
    assert abs(np.mean(u.profile_slope)) < 0.02


def walks(t=400, n=200):
    """Unit-variance random-walk displacements [t][n][3] (D = 1/2 per axis at dt = 1)."""
    return np.ascontiguousarray(np.cumsum(RNG.normal(0, 1.0, (t, n, 3)), axis=0))


def test_msd_advective_window_warns():
    u = walks()
    u[:, :, 0] += 3.0 * np.arange(u.shape[0])[:, None] * RNG.normal(0, 1, u.shape[1])  # ballistic x
    with pytest.warns(grantraj.GrantrajWarning, match="advective, not diffusive.*M_xx") as rec:
        m = grantraj.MSD(blocks=4).compute(np.ascontiguousarray(u), dt=1.0, fit_time=(5, 40))
    assert len(rec) == 1 and m.D[0, 0] > 50 * m.D[1, 1]


def test_msd_saturating_along_a_wall_warns_only_where_bounded():
    u = walks()
    u[:, :, 2] = np.clip(u[:, :, 2], -2.0, 2.0)  # z confined to a gap of 4: M_zz saturates
    u = np.ascontiguousarray(u)
    with pytest.warns(grantraj.GrantrajWarning, match="along z, a bounded direction") as rec:
        grantraj.MSD(blocks=4).compute(u, dt=1.0, fit_time=(20, 80), periodic=(True, True, False))
    assert len(rec) == 1
    # The same MSD in a periodic box: a slow z is no wall's doing, so nothing is said.
    m = no_warning(lambda: grantraj.MSD(blocks=4).compute(u, dt=1.0, fit_time=(20, 80)))
    assert m.D[2, 2] < 0.2 * m.D[0, 0]


def test_msd_diffusive_is_silent():
    m = no_warning(lambda: grantraj.MSD(blocks=4).compute(walks(), dt=1.0, fit_time=(5, 40)))
    # D = 1/2 per axis; 80000 steps per axis: a few per cent.
    assert np.allclose(np.diag(m.D), 0.5, rtol=0.08)


def kt(D):
    return grantraj.KineticTheory(phi=0.55, restitution=0.7).compute(
        np.eye(3) * D, np.zeros((3, 3)), 0.01, 0.0, 2.0)


def test_kinetic_theory_empirical_ratio_outside_range_warns():
    # 0.05 * 2 * 1^2 = 0.1: D = 5 is a ratio of 50 (a mean flow left in D).
    with pytest.warns(grantraj.GrantrajWarning, match="outside 0.1..10") as rec:
        k = kt(5.0)
    assert len(rec) == 1 and k.empirical_ratio == pytest.approx(50.0, rel=1e-12)


def test_kinetic_theory_empirical_ratio_inside_range_is_silent():
    assert no_warning(lambda: kt(0.1)).empirical_ratio == pytest.approx(1.0, rel=1e-12)


def test_warnings_filter_error_raises_and_nothing_goes_to_stderr(capfd):
    with warnings.catch_warnings():
        warnings.simplefilter("error", grantraj.GrantrajWarning)
        with pytest.raises(grantraj.GrantrajWarning, match="outside 0.1..10"):
            kt(5.0)
    with pytest.warns(grantraj.GrantrajWarning):
        kt(5.0)
    assert "warning" not in capfd.readouterr().err
    assert issubclass(grantraj.GrantrajWarning, UserWarning)
