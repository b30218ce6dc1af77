"""Error estimates of the headline values: ``errors`` of simulate, ``<name>_error`` of the CLI
and sweeps.

Every headline value (max|ψ_A|, t_snap, μ_snap, t_max, the amplification and the growth)
carries ``2 |value(tol) - value(tol/100)|`` from a second run at hundredfold tighter tolerances
(:meth:`truss.Experiment.estimated_error`). Here it is compared with the actual error, the
difference from a converged run (rtol 1e-13), on a grid of rates, phases, models, both paths and
three tolerances.
"""

from __future__ import annotations

import itertools
import json

import numpy as np
import pytest

from truss.dynamics import Experiment, phase_envelope, simulate
from truss.dynamics import _simulate as S
from truss.sweeps import phase_grid, sweep

BASE = dict(dalpha=1e-3, psi_a0=1e-3, protocol="slow-manifold")
RATES = (0.05, 0.3, 1.0, 3.0)  # per t_osc
PHASES = (0.0, 2.5)
MODELS = ("linear", "quartic")
TOLERANCES = ((1e-6, 1e-9), (1e-8, 1e-11), (1e-10, 1e-12))


def _converged(model, rate, phase):
    """The converged values and how well they are known (their change between rtol 1e-13 and
    SciPy's floor 2.2e-14, plus round-off)."""
    kw = dict(BASE, rate=rate, phase=phase, model=model, error_estimate=False, atol=1e-16)
    a, b = simulate(rtol=1e-13, **kw), simulate(rtol=2.3e-14, **kw)
    out = {}
    for key in S.ERROR_KEYS:
        va, vb = getattr(a, key), getattr(b, key)
        out[key] = (va, 10 * abs(va - vb) + 1e-14 * abs(va))
    return out


@pytest.fixture(scope="module")
def comparison():
    rows = []
    for model, rate, phase in itertools.product(MODELS, RATES, PHASES):
        conv = _converged(model, rate, phase)
        for method, (rtol, atol) in itertools.product(("reference", "fast"), TOLERANCES):
            kw = dict(BASE, rate=rate, phase=phase, model=model, method=method)
            r = simulate(rtol=rtol, atol=atol, **kw)
            for key in S.ERROR_KEYS:
                value, (ref, known) = getattr(r, key), conv[key]
                rows.append((key, abs(value - ref), r.errors[key], known, (model, rate, phase)))
    return rows


def test_estimates_bound_the_actual_error(comparison):
    # Where the actual error is above what the converged run can resolve: the estimate is at
    # least the actual error in all but a few per cent of the values (DOP853's global error is
    # not monotonic in the tolerance, so this is not a theorem) and never far below it; and it
    # is not absurdly pessimistic. Measured on this grid (528 resolved values): 1.7 to 6.2
    # times the actual error, median 2.0; on a 1728-value grid with rates down to 0.02 one
    # estimate was at 0.42 of it.
    resolved = [(act, est) for _, act, est, known, _ in comparison if act > known]
    assert len(resolved) > 0.7 * len(comparison)
    ratio = np.array([est / act for act, est in resolved])
    assert np.mean(ratio >= 1.0) >= 0.98, np.sort(ratio)[:10]
    assert ratio.min() > 0.3, np.sort(ratio)[:5]
    assert ratio.max() < 1e4, np.sort(ratio)[-5:]
    assert np.median(ratio) == pytest.approx(2.0, rel=0.2)  # |v(tol) - v(tol/100)| ~ error


def test_estimates_are_not_larger_than_needed_where_the_error_is_round_off(comparison):
    # Values that agree with the converged run to what it can resolve get estimates of the
    # same size, not tolerance-sized ones (1e-8 absolute is far above any of them).
    for key, act, est, known, case in comparison:
        if act <= known:
            assert est < max(1e4 * known, 1e-8), (key, case, act, est, known)


def test_estimated_error_definition():
    exp = Experiment(rate=0.1, rtol=1e-9, atol=1e-12)
    tight = exp.tightened()
    assert (tight.rtol, tight.atol) == pytest.approx((1e-11, 1e-14), rel=1e-15)
    assert tight.error_estimate is False
    assert Experiment(rate=0.1, rtol=1e-13).tightened().rtol == pytest.approx(2.22e-14, rel=1e-3)
    r = simulate(exp)
    t = simulate(tight)
    assert r.errors["t_snap"] == 2 * abs(r.t_snap - t.t_snap)
    assert r.errors["max_abs_psi_a"] == 2 * abs(r.max_abs_psi_a - t.max_abs_psi_a)
    assert r.errors["amplification"] is None and r.errors["growth"] is None  # no psi_a0, dalpha
    assert set(r.errors) == set(S.ERROR_KEYS)
    assert simulate(exp.replace(error_estimate=False)).errors == {}  # no estimate: none
    # the values are those of the run at the experiment's own tolerances
    assert r.max_abs_psi_a == simulate(exp.replace(error_estimate=False)).max_abs_psi_a


def test_summary_and_cli_json_carry_the_estimates(capsys):
    from truss.cli import main

    res = simulate(0.2, dalpha=1e-3, psi_a0=2e-3)
    summary = res.summary()
    for key in S.ERROR_KEYS:
        assert summary[f"{key}_error"] == res.errors[key] and res.errors[key] >= 0
    assert summary["growth_error"] == pytest.approx(summary["max_abs_psi_a_error"] / 1e-3)
    assert main(["simulate", "--rate", "0.2", "--dalpha", "1e-3", "--gamma", "2", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert {f"{k}_error" for k in S.ERROR_KEYS} <= set(out)
    assert out["max_abs_psi_a_error"] == summary["max_abs_psi_a_error"]
    argv = ["simulate", "--rate", "0.2", "--dalpha", "1e-3", "--no-error-estimate", "--json"]
    assert main(argv) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["max_abs_psi_a_error"] is None and out["experiment"]["error_estimate"] is False


@pytest.mark.parametrize("method", ["fast", "reference"])
def test_sweep_error_variables_equal_those_of_simulate(method):
    kw = dict(dalpha=1e-3, gamma=1.0, phase=phase_grid(2), progress=False, n_workers=1)
    ds = sweep([0.1, 1.0], method=method, **kw)
    for key in (*S.ERROR_KEYS, "at_window_end"):
        assert ds[f"{key}_error" if key != "at_window_end" else key].dims == ds.max_abs_psi_a.dims
    assert ds["at_window_end"].dtype == bool
    pt = ds.isel(rate=1, dalpha=0, gamma=0, phase=1)
    one = simulate(1.0, dalpha=1e-3, psi_a0=1e-3, phase=float(pt.phase), method=method, rtol=1e-10)
    e = one.errors
    assert float(pt.max_abs_psi_a_error) == pytest.approx(e["max_abs_psi_a"], rel=1e-6)
    assert float(pt.t_snap_error) == pytest.approx(e["t_snap"], rel=1e-6, abs=1e-15)
    assert float(pt.growth_error) == pytest.approx(e["growth"], rel=1e-6)
    assert ds["t_snap_error"].attrs["units"] == "t_osc"
    off = sweep([0.1], method=method, error_estimate=False, **kw)
    assert not any(name.endswith("_error") for name in off.data_vars)


def test_inner_loops_skip_the_estimate(monkeypatch):
    # phase_envelope's grid and refinement need values only: one run per phase, not two.
    calls = []
    real = S._simulate_once
    monkeypatch.setattr(S, "_simulate_once", lambda exp: calls.append(exp) or real(exp))
    phase_envelope(0.3, nphase=4, refine=False, dalpha=1e-3, psi_a0=1e-3, method="fast")
    assert len(calls) == 4 and not any(e.error_estimate for e in calls)
