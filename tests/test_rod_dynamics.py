"""Rod time stepping: convergence orders, Newmark energy conservation, implicit-Euler decay,
mirror symmetry and linearity of the asymmetry in the forcing and in the imperfection."""

import math

import numpy as np
import pytest

from truss import _rodcore as rc
from truss.rod import ArchSpec, Protocol, arch_equilibrium, modes, run
from truss.rod._core import make_config

TS = 0.108


def _state_at(arch, proto, t_end):
    """θ and h at t_end (t* units) of the raw core run (no snap required)."""
    cfg = make_config(arch, proto, t_end=t_end * TS, t_after_snap=-1.0)
    r = rc.run_arch(cfg)
    assert r["t"][-1] == pytest.approx(t_end * TS, rel=1e-12)
    return np.array([r["theta"][-1], r["h"][-1]])


def _orders(values):
    """Observed orders from successive differences of a sequence refined by halving."""
    d = [np.max(np.abs(values[i] - values[i + 1])) for i in range(len(values) - 1)]
    return [math.log2(d[i] / d[i + 1]) for i in range(len(d) - 1)]


def _modal_v0(arch):
    eq = arch_equilibrium(arch, 0.35)
    md = modes(arch, eq["hessian_band"], k=2, t_star=TS)
    phi = md["vectors"][:, 0] + md["vectors"][:, 1]  # lowest antisymmetric + symmetric modes
    return 0.1 * phi / np.abs(phi).max(), md


@pytest.mark.parametrize(("scheme", "expected"), [("newmark", 2.0), ("implicit-euler", 1.0)])
def test_time_step_convergence_order(scheme, expected):
    # finite-amplitude free oscillation (θ up to 0.02 rad, nonlinear) of the imperfect arch.
    # Loaded runs are not used here: the stiff axial modes (period ~ 0.006 t* at
    # extensibility 1e-7) are never resolved by these steps and Newmark keeps whatever the
    # loading puts into them undamped, which blurs the observed order at the 1e-6 level
    # (see docs/reproduction/rod.rst); the free oscillation barely excites them.
    arch = ArchSpec(n_nodes=41, dalpha=0.1)
    v0, _ = _modal_v0(arch)
    vals = []
    for k in (20, 40, 80, 160):
        proto = Protocol(rate=1.0, t_hold=1e6, scheme=scheme, dt=0.6 / k)
        cfg = make_config(arch, proto, t_end=0.6 * TS, t_after_snap=-1.0)
        cfg.v0 = list(v0)
        r = rc.run_arch(cfg)
        vals.append(np.array([r["theta"][-1], r["h"][-1]]))
    orders = _orders(vals)
    assert all(abs(o - expected) < 0.2 for o in orders), orders


def test_mesh_convergence_order_of_the_dynamics():
    vals = [
        _state_at(
            ArchSpec(n_nodes=n, dalpha=0.1),
            Protocol(loading="one-end", rate=0.5, t_ramp=0.1, dt=0.001),
            0.3,
        )
        for n in (21, 41, 81)
    ]
    # time error (Newmark, dt = 0.001 t*) is ~1e-6 relative and nearly mesh-independent, so
    # the differences measure the O(h²) spatial error
    (order,) = _orders(vals)
    assert 1.8 < order < 2.2, order


def _free_run(arch, scheme, dt, t_end, *, force=0.0, v0=None):
    proto = Protocol(rate=1.0, t_hold=1e6, force=force, force_duration=0.05, scheme=scheme, dt=dt)
    cfg = make_config(arch, proto, t_end=t_end * TS, t_after_snap=-1.0)
    if v0 is not None:
        cfg.v0 = list(v0)
    r = rc.run_arch(cfg)
    return r


def test_newmark_conserves_energy_over_many_periods():
    arch = ArchSpec(n_nodes=41)
    eq = arch_equilibrium(arch, 0.35)
    md = modes(arch, eq["hessian_band"], k=2, t_star=TS)
    # a finite-amplitude mix of the two lowest modes (θ up to 0.02 rad ≈ α/5: nonlinear regime)
    phi = md["vectors"][:, 0] + md["vectors"][:, 1]
    v0 = 0.1 * phi / np.abs(phi).max()
    t_end = 50 * md["period"][0]  # 50 periods of the lowest mode
    devs = []
    for dt in (0.02, 0.01):
        r = _free_run(arch, "newmark", dt, t_end, v0=v0)
        e = r["e_kin"] + r["e_bend"] + r["e_stretch"]
        dev = np.abs(e - e[0]) / r["e_kin"][0]  # relative to the oscillation energy
        half = len(dev) // 2
        devs.append(dev.max())
        # no secular drift: the second 25 periods deviate no more than the first 25 (+10 %)
        assert dev[half:].max() < 1.1 * dev[:half].max()
    # average-acceleration Newmark is exactly conservative for linear systems; the nonlinear
    # defect is O(dt²) and bounded. Stated bound: 2e-4 of the oscillation energy at dt = 0.01 t*
    assert devs[1] < 2e-4, devs
    assert 3.0 < devs[0] / devs[1] < 5.0, devs  # ≈ 4: second order in dt


def test_implicit_euler_decay_matches_its_amplification_factor():
    arch = ArchSpec(n_nodes=41)
    eq = arch_equilibrium(arch, 0.35)
    md = modes(arch, eq["hessian_band"], k=2, t_star=TS)
    omega, phi = md["omega"][0], md["vectors"][:, 0]
    dt = 0.05  # t*
    nsteps = 100
    amp = 1e-4  # linear regime: nonlinear corrections ~ (amp/ω)/α ~ 1e-4 relative
    r = _free_run(arch, "implicit-euler", dt, nsteps * dt, v0=amp * phi / np.linalg.norm(phi))
    e = r["e_kin"] + r["e_bend"] + r["e_stretch"] - (r["e_bend"][0] + r["e_stretch"][0])
    e_pert = e - 0.0
    n = len(e) - 1
    assert n == nsteps
    h = dt * TS
    # linear IE on a mode of frequency ω: (ωx, v) is multiplied by a scaled rotation of modulus
    # (1 + ω²h²)^(-1/2) per step, so the modal energy decays exactly by (1 + ω²h²)^(-n)
    predicted = (1 + (omega * h) ** 2) ** (-n)
    measured = e_pert[-1] / e_pert[0]
    # e_pert ≈ 1e-10 against an elastic energy 0.3: round-off ~ 1e-16·0.3/1e-10 ~ 1e-6
    assert measured == pytest.approx(predicted, rel=2e-3)
    assert predicted < 0.5  # the test sees a real decay


def test_symmetric_arch_stays_symmetric_through_snap():
    res = run(ArchSpec(n_nodes=41), Protocol(rate=0.5, dt=0.01))
    assert res.t_snap is not None
    # round-off seeds ~1e-16 amplified by the snap; bound well below any physical asymmetry
    assert res.theta_max < 1e-10
    assert res.h.max() > 0 > res.h.min()  # it did snap from h < 0 to h > 0


def test_theta_max_is_linear_in_force_and_imperfection():
    base = ArchSpec(n_nodes=41)
    p = dict(rate=0.5, dt=0.01)
    f1 = run(base, Protocol(force=0.2, **p)).theta_max
    f2 = run(base, Protocol(force=0.4, **p)).theta_max
    # θ_max ~ 1e-3 rad: the cubic nonlinearity changes the ratio by O(θ²/α²) ~ 1e-4
    assert f2 / f1 == pytest.approx(2.0, rel=1e-2)
    d1 = run(ArchSpec(n_nodes=41, dalpha=1e-3), Protocol(**p))
    d2 = run(ArchSpec(n_nodes=41, dalpha=2e-3), Protocol(**p))
    assert d2.theta_max / d1.theta_max == pytest.approx(2.0, rel=1e-2)
    assert d2.growth == pytest.approx(d1.growth, rel=1e-2)  # G = θ_max/δα independent of δα
    # mirror symmetry: δα̂ → −δα̂ flips θ
    dm = run(ArchSpec(n_nodes=41, dalpha=-1e-3), Protocol(**p))
    assert dm.theta_max_signed == pytest.approx(-d1.theta_max_signed, rel=1e-6)
