"""Rod sweeps: each point is one run of the rod solver; symmetries; failures recorded; error
estimate against a refined run. Tiny grids on a coarse mesh (21 nodes)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from truss import rod
from truss.sweeps import phase_grid, rod_sweep

ARCH = rod.ArchSpec(n_nodes=21)
PROTO = rod.Protocol(window="snap")


def _antisymmetric_period(arch, mu0, t_star):
    # the lowest-frequency antisymmetric mode of the perfect arch (checked against the closed
    # form of the compressed clamped beam in tests/test_rod_modes.py)
    return rod.antisymmetric_period(dataclasses.replace(arch, dalpha=0.0), mu0, t_star)


@pytest.fixture(scope="module")
def ds():
    with pytest.warns(RuntimeWarning, match="4 of 12 sweep points failed"):
        return rod_sweep(
            ARCH,
            PROTO,
            rate=[0.5, 2.0],
            dalpha=[-0.05, 0.05, 0.5],
            force=[0.0, 1.5],
            phase=[0.0],
            error_estimate=False,
            progress=False,
        )


def test_point_equals_one_rod_run(ds):
    # the precursor pulse lasts half the antisymmetric period, the unloading starts after it
    t_a = _antisymmetric_period(ARCH, PROTO.mu0, PROTO.t_star)
    proto = dataclasses.replace(PROTO, rate=2.0, force=1.5, force_duration=t_a / 2, t_hold=t_a / 2)
    r = rod.run(dataclasses.replace(ARCH, dalpha=0.05), proto)
    pt = ds.sel(rate=2.0, dalpha=0.05, force=1.5, phase=0.0)
    assert float(pt.theta_max) == r.theta_max
    assert float(pt.mu_snap) == r.mu_snap
    assert float(pt.amplification) == r.amplification
    assert float(pt.gamma_measured) == pytest.approx(r.theta_osc / (ARCH.alpha * 0.05), rel=1e-15)
    assert float(pt.t_snap) == pytest.approx(r.t_snap - t_a / 2, rel=1e-14)
    assert ds["theta_max"].attrs["units"] == "rad" and ds["rate"].attrs["units"] == "1/(t*)"


def test_mirror_symmetry_without_precursor(ds):
    # without a precursor the arch with dalpha and -dalpha are mirror images: the same
    # |theta|_max and snap mu (round-off of the Newton iterations only)
    a = ds.sel(force=0.0, dalpha=0.05)
    b = ds.sel(force=0.0, dalpha=-0.05)
    np.testing.assert_allclose(a.theta_max, b.theta_max, rtol=1e-7)
    np.testing.assert_allclose(a.mu_snap, b.mu_snap, rtol=1e-9)
    np.testing.assert_allclose(a.growth, -b.growth, rtol=1e-7)  # G = theta_max/delta alpha


def test_failing_points_are_recorded_and_the_others_complete(ds):
    # dalpha = 0.5 on 21 nodes: the imperfection lifts the fold above mu0 = 0.35, the static
    # solve of the inverted state fails (a genuine edge of validity): recorded, not raised
    bad = ds.sel(dalpha=0.5)
    assert (bad.status == 2).all() and np.isnan(bad.theta_max).all()
    assert all("no inverted equilibrium" in str(m) for m in bad.error_message.values.ravel())
    good = ds.sel(dalpha=[-0.05, 0.05])
    assert (good.status == 1).all() and np.isfinite(good.theta_max).all()
    assert (good.error_message == "").all()


def test_phase_does_not_matter_without_precursor():
    out = rod_sweep(
        ARCH,
        PROTO,
        rate=1.0,
        dalpha=0.05,
        force=0.0,
        phase=[0.0, math.pi],
        error_estimate=False,
        progress=False,
    )
    v = out.theta_max.values.ravel()
    assert v[0] == pytest.approx(v[1], rel=1e-7)


def test_error_estimate_bounds_the_error_of_a_refined_run():
    out = rod_sweep(ARCH, PROTO, rate=0.5, dalpha=0.05, progress=False)
    pt = out.isel(rate=0, dalpha=0, force=0, phase=0)
    fine = rod.run(
        dataclasses.replace(ARCH, dalpha=0.05),
        dataclasses.replace(PROTO, rate=0.5, dt=PROTO.dt / 8),
    )
    for key, ref in (("theta_max", fine.theta_max), ("mu_snap", fine.mu_snap)):
        err = abs(float(pt[key]) - ref)
        assert err <= float(pt[f"{key}_error"]), key


def test_gamma_axis_sets_the_free_oscillation_of_the_pulse():
    # gamma = theta_pulse / (alpha dalpha): the pulse's force is chosen so that, in the perfect
    # arch held at mu0, the free oscillation it leaves has amplitude gamma alpha |dalpha|.
    # Checked by an independent run at that force. The calibration is linear (unit force), so
    # the amplitude is off by the pulse's nonlinearity, O((theta/alpha)^2): 2.5e-4 at
    # gamma = 0.5 (theta = 0.025 alpha), 1e-2 at gamma = 2 (theta = 0.1 alpha).
    gammas, d = [0.0, 0.5, 2.0], 0.05
    out = rod_sweep(
        ARCH, PROTO, rate=1.0, dalpha=d, gamma=gammas, error_estimate=False, progress=False
    )
    assert out["gamma"].dims == ("gamma",) and out["force"].dims[2] == "gamma"
    forces = out["force"].values.ravel()
    assert forces[0] == 0.0
    t_a = _antisymmetric_period(ARCH, PROTO.mu0, PROTO.t_star)
    for g, f in zip(gammas[1:], forces[1:], strict=True):
        free = dataclasses.replace(
            PROTO,
            rate=1.0,
            force=float(f),
            force_duration=t_a / 2,
            t_hold=1.5 * t_a,
            theta_osc_window=t_a,
            window="to-snap",
        )
        r = rod.run(ARCH, free)
        want = g * ARCH.alpha * d
        assert r.theta_osc == pytest.approx(want, rel=(want / ARCH.alpha) ** 2 + 1e-4)
    # gamma = 0 is the sweep without a precursor
    plain = rod_sweep(ARCH, PROTO, rate=1.0, dalpha=d, error_estimate=False, progress=False)
    assert out.theta_max.isel(gamma=0).values.ravel()[0] == plain.theta_max.values.ravel()[0]
    # a larger precursor gives a larger phase envelope of theta_max (the mode is amplified, not
    # damped); at one phase it need not: phase 0 is an unfavourable one here (the paper's
    # appendix on the importance of phase)
    env = rod_sweep(
        ARCH,
        PROTO,
        rate=1.0,
        dalpha=d,
        gamma=gammas,
        phase=phase_grid(6),
        error_estimate=False,
        progress=False,
    )
    assert np.all(np.diff(env.theta_max.max("phase").values.ravel()) > 0)


def test_rod_error_control_is_the_rods_own():
    # with accuracy= the values and estimates are those of truss.rod.run(accuracy=...)
    out = rod_sweep(ARCH, PROTO, rate=0.5, dalpha=0.05, accuracy=0.01, progress=False)
    pt = out.isel(rate=0, dalpha=0, force=0, phase=0)
    r = rod.run(
        dataclasses.replace(ARCH, dalpha=0.05), dataclasses.replace(PROTO, rate=0.5), accuracy=0.01
    )
    assert float(pt.theta_max) == r.theta_max
    assert float(pt.theta_max_error) == r.errors["total"]["theta_max"]
    assert float(pt.dt_used) == r.errors["dt"] < PROTO.dt
    assert "step doubling" in out.attrs["error_method"]
