"""The physical windows "first-stroke", "unstable-region" and "to-zero" and ``at_window_end``.

The window ends are checked against a trajectory computed here independently of both paths:
SciPy ``solve_ivp`` directly on the generated right-hand side
``truss.codegen.load_model(m).rhs(t, y, *params)`` with ``μ(t) = μ0 - r t``, its events on
``ψ_S``, ``dψ_S/dt`` and ``μ`` (definitions in :mod:`truss.dynamics._protocols`). Differences are
measured in units of the tolerance, ``|a - b| / (atol + rtol |b|)``, as in tests/test_fast.py.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from truss import ParameterError, codegen
from truss.constants import T_OSC
from truss.dynamics import Experiment, simulate
from truss.dynamics import _protocols as P
from truss.dynamics._core import run_core as _run_core

RTOL, ATOL = 1e-10, 1e-13
NEW_WINDOWS = ("first-stroke", "unstable-region", "to-zero")


def _normalised(a, b):
    return abs(a - b) / (ATOL + RTOL * abs(b))


def _independent_ends(exp: Experiment) -> dict:
    """t_snap and the ends of the three windows (natural time) from solve_ivp's events."""
    mod = codegen.load_model(exp.model)
    c = codegen.coefficient_values(exp.beta, exp.l0c)
    r, mu0 = exp.rate_natural, exp.mu0
    rest = [{"dalpha": exp.dalpha, "beta": exp.beta, "l0c": exp.l0c}[n] for n in mod.PARAMS[1:]]

    def rhs(t, y):
        return mod.rhs(t, y, mu0 - r * t, *rest)

    def snap(t, y):
        return y[0]

    def stroke(t, y):
        return y[2]

    def unstable(t, y):
        return mu0 - r * t - c["b1"] / c["b2"]

    def zero(t, y):
        return mu0 - r * t

    snap.direction, stroke.direction, unstable.direction, zero.direction = 1, -1, -1, -1
    t1 = mu0 / r + 30.0  # past mu = 0, the snap and the end of the stroke
    sol = solve_ivp(
        rhs,
        (0.0, t1),
        np.asarray(exp.y0),
        method="DOP853",
        rtol=1e-12,
        atol=1e-15,
        events=[snap, stroke, unstable, zero],
    )
    assert sol.status == 0, sol.message
    t_snap = sol.t_events[0][0]
    strokes = sol.t_events[1][sol.t_events[1] > t_snap]
    return {
        "t_snap": t_snap,
        "first-stroke": strokes[0],
        "unstable-region": sol.t_events[2][0],
        "to-zero": sol.t_events[3][0],
    }


# rate per t_osc: 0.05 snaps before mu = b1/b2 (an interior maximum in every window), 3.0 after
# it and after mu = 0 (the lag of fast unloading), 0.5 in between.
CASES = [
    dict(rate=0.05, protocol="slow-manifold", phase=0.0),
    dict(rate=0.5, protocol="rest", phase=1.0),
    dict(rate=3.0, protocol="slow-manifold", phase=2.0, model="quartic"),
]


@pytest.fixture(scope="module", params=CASES, ids=lambda c: f"rate={c['rate']}")
def case(request):
    kw = dict(request.param)
    kw["rate"] /= T_OSC  # per natural time: results are in natural time here
    exp = Experiment(
        dalpha=1e-3,
        psi_a0=1e-3,
        rtol=RTOL,
        atol=ATOL,
        error_estimate=False,
        time_unit="natural",
        **kw,
    )
    return exp, _independent_ends(exp)


@pytest.mark.parametrize("method", ["reference", "fast"])
@pytest.mark.parametrize("window", NEW_WINDOWS)
def test_window_ends_agree_with_an_independent_trajectory(case, window, method):
    # The mu-level ends are roots of an explicit function of time (agreement to round-off);
    # the end of the stroke is a root on the dense output, accurate to the integration error.
    exp, ends = case
    res = simulate(exp.replace(window=window, method=method))
    assert res.window[0] == 0.0
    assert _normalised(res.window[1], ends[window]) < 50
    assert _normalised(res.t_snap, ends["t_snap"]) < 50
    if window != "first-stroke":
        assert res.window[1] == pytest.approx(ends[window], rel=1e-14)
    # the window contains its maximum and the run covers the window and the snap
    assert 0.0 <= res.t_max <= res.window[1]
    assert res.t[-1] >= max(res.window[1], res.t_snap) * (1 - 1e-15)


def test_mu_windows_may_end_before_the_snap(case):
    # Fast unloading: mu = b1/b2 (and mu = 0) are reached before the snap; the window ends there
    # and the snap is still located (it is required, as for every named window).
    exp, ends = case
    c = exp.coefficients
    for window, level in (("unstable-region", c["b1"] / c["b2"]), ("to-zero", 0.0)):
        res = simulate(exp.replace(window=window))
        assert exp.mu0 - exp.rate_natural * res.window[1] == pytest.approx(level, abs=1e-14)
        if ends[window] < ends["t_snap"]:
            assert res.window[1] < res.t_snap and res.mu_snap < level
            assert res.trajectory.t_end == pytest.approx(res.t_snap_natural, rel=1e-15)


WINDOW_CASES = [
    dict(rate=0.02, dalpha=1e-3, psi_a0=1e-2, phase=0.3),
    dict(rate=0.1, dalpha=1e-3, psi_a0=1e-3, protocol="slow-manifold"),
    dict(rate=0.4, dalpha=2e-2, psi_a0=0.0, protocol="ramp", t_ramp=0.5),
    dict(rate=1.0, dalpha=1e-3, psi_a0=1e-2, phase=4.0, model="quartic"),
    dict(rate=5.0, dalpha=-1e-3, psi_a0=1e-3, phase=1.0),
    dict(rate=0.3, dalpha=1e-2, psi_a0=1e-2, model="exact", alpha=0.1),
]


@pytest.mark.parametrize("window", NEW_WINDOWS)
@pytest.mark.parametrize(
    "kw", WINDOW_CASES, ids=lambda c: ",".join(f"{k}={v}" for k, v in c.items())
)
def test_fast_agrees_with_reference(kw, window):
    # Budget of tests/test_fast.py: 50 tolerance units for values, 1e-4 for the location of a
    # maximum (determined only to the square root of the value's error).
    kw = dict(kw, window=window, rtol=RTOL, atol=ATOL, error_estimate=False)
    ref, fast = simulate(method="reference", **kw), simulate(method="fast", **kw)
    assert _normalised(fast.max_abs_psi_a, ref.max_abs_psi_a) < 50
    assert _normalised(fast.window[1], ref.window[1]) < 50
    assert _normalised(fast.t_snap, ref.t_snap) < 50
    assert abs(fast.t_max - ref.t_max) < 1e-4 * max(1.0, ref.t_max)
    assert fast.at_window_end == ref.at_window_end


def test_at_window_end_flags_a_window_that_cuts_a_growing_psi_a():
    # Slow unloading (0.05 per t_osc): psi_A is still growing one t_osc after the snap and at
    # the snap itself, so through-snap and to-snap report the window's length; the first
    # stroke holds an interior maximum. Both paths agree on the flag.
    for method in ("reference", "fast"):
        kw = dict(dalpha=1e-3, psi_a0=1e-3, protocol="slow-manifold", method=method)
        for window, at_end in (("through-snap", True), ("to-snap", True), ("first-stroke", False)):
            res = simulate(0.05, window=window, error_estimate=False, **kw)
            assert res.at_window_end is at_end, (method, window)
            assert (res.t_max == res.window[1]) is at_end
            assert res.summary()["at_window_end"] is at_end
        # an explicit window that closes while |psi_A| grows: its end is the maximum
        res = simulate(0.05, window=(0.0, 3.2), error_estimate=False, **kw)
        assert res.at_window_end and res.t_max == res.window[1]
        res = simulate(0.05, window=(0.0, 3.4), error_estimate=False, **kw)
        assert not res.at_window_end and res.t_max < 3.4


def test_at_window_end_definition():
    assert P.at_window_end(10.0, 10.0) and P.at_window_end(10.0 + 1e-14, 10.0)
    assert not P.at_window_end(10.0 - 1e-12, 10.0)
    assert not P.at_window_end(1.0, float("nan"))
    np.testing.assert_array_equal(P.at_window_end([1.0, 2.0], [1.0, 3.0]), [True, False])


def test_default_window_is_first_stroke():
    assert Experiment().window == P.DEFAULT_WINDOW == "first-stroke"
    assert P.WINDOWS[0] == "first-stroke"
    with pytest.raises(ValueError, match="located by the integrator"):
        P.window_end("first-stroke", 1.0, 9.477)


def test_fast_core_rejects_a_start_below_the_window_level():
    # The compiled core checks mu0 against the level where the window ends (the experiment
    # object cannot get there: mu0 > mu_c > b1/b2 > 0 is validated on construction).
    exp = Experiment(rate=0.3, window="to-zero")
    model, params, kw, _, _ = exp.fast_arguments
    with pytest.raises(ParameterError, match="mu0 must be above the level"):
        _run_core(model, exp.y0, params, {**kw, "mu0": -0.1})
