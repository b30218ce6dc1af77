"""The compiled fast path on the truss models: generated C++ vs Python, fast vs reference.

Fast and reference paths are independent implementations of the same experiment (C++ DOP853 +
dense-output root finding vs SciPy ``solve_ivp`` + events + Brent on its ``OdeSolution``), from
the same generated equations. Their difference is compared with the integration tolerance
through the tolerance-normalised error ``|fast - ref| / (atol + rtol |ref|)``.
"""

from __future__ import annotations

import importlib

import numpy as np
import pytest
import truss._odecore as oc

from truss import ParameterError  # noqa: E402
from truss.dynamics import (  # noqa: E402
    Experiment,
    available_models,
    critical_rate,
    run_fast,
    run_fast_batch,
    simulate,
)
from truss.dynamics._fast import _integrate_fast  # noqa: E402


def test_every_model_is_compiled_into_the_fast_path():
    assert set(available_models()) == {"linear", "quartic", "exact"}


def _gen(model):
    return importlib.import_module(f"truss._generated.{model}")


@pytest.mark.parametrize("model", ["linear", "quartic", "exact"])
def test_compiled_rhs_equals_generated_python_rhs(model, rng):
    # Same symbolic equations printed to C++ and to Python: equal to round-off (1e-13 relative
    # to the largest term; the two printers order operations differently).
    mod = _gen(model)
    for _ in range(20):
        if model == "exact":
            alpha = rng.uniform(0.01, 0.3)
            p = np.array([rng.uniform(0.2, 0.4), rng.uniform(-0.3, 0.3), alpha, 0.11, 0.655])
            z = np.array([rng.uniform(-1.5, 1.5), rng.uniform(-0.5, 0.5), *rng.normal(size=2)])
            y = np.asarray(mod.from_reduced(z, *p), dtype=float)
        else:
            p = np.array(
                [
                    rng.uniform(0.0, 0.5),
                    rng.uniform(-0.3, 0.3),
                    rng.uniform(0.05, 0.2),
                    rng.uniform(0.4, 1.0),
                ]
            )
            y = rng.normal(size=4)
        t = rng.uniform(0, 10)
        got = oc._rhs(model, t, y, p)[0]
        want = np.asarray(mod.rhs(t, y, *p), dtype=float)
        scale = np.abs(want).max() + 1e-300
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-13 * scale)


def test_compiled_exact_observables_equal_generated_to_reduced(rng):
    # The C++ conversion (masses' coordinates -> psi_S, psi_A and rates) mirrors the generated
    # truss._generated.exact.to_reduced; the psi components do not depend on mu.
    mod = _gen("exact")
    for _ in range(20):
        alpha = rng.uniform(0.01, 0.3)
        p = np.array([rng.uniform(0.2, 0.4), rng.uniform(-0.3, 0.3), alpha, 0.11, 0.655])
        z = np.array([rng.uniform(-1.5, 1.5), rng.uniform(-0.5, 0.5), *rng.normal(size=2)])
        y = np.asarray(mod.from_reduced(z, *p), dtype=float)
        got = np.array(oc._observe("exact", y, p))
        want = np.asarray(mod.to_reduced(y, *p), dtype=float)[:4]
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-13)


# Hard cases of issue 3: rates 0.005 .. 5 per t_osc, delta alpha 1e-9 .. 0.3, gamma 0 .. 100
# (and the critical rate +-1e-6 below); both paths at rtol 1e-10, atol 1e-13.
RTOL, ATOL = 1e-10, 1e-13
GRID = [
    dict(rate=r, dalpha=d, gamma=g)
    for r in (0.05, 0.5, 5.0)
    for d in (1e-9, 1e-3, 0.3)
    for g in (0.0, 1.0, 100.0)
] + [
    dict(rate=0.005, dalpha=1e-3, gamma=1.0),
    dict(rate=0.05, dalpha=1e-3, gamma=1.0, model="quartic"),
    dict(rate=0.5, dalpha=0.3, gamma=1.0, model="quartic"),
    dict(rate=0.1, dalpha=1e-3, gamma=10.0, protocol="slow-manifold"),
    dict(rate=0.1, dalpha=1e-3, gamma=10.0, protocol="ramp"),
    dict(rate=0.1, dalpha=1e-3, gamma=10.0, window="to-snap"),
    dict(rate=0.1, dalpha=1e-3, gamma=10.0, window="through-snap"),
    dict(rate=5.0, dalpha=1e-3, gamma=1.0, window="unstable-region"),
    dict(rate=0.05, dalpha=0.3, gamma=1.0, window="to-zero", model="quartic"),
    dict(rate=0.1, dalpha=1e-2, gamma=1.0, model="exact", alpha=0.1),
]


def _both(case, **extra):
    case = dict(case)
    gamma = case.pop("gamma")
    kw = dict(psi_a0=gamma * abs(case["dalpha"]), phase=0.9, rtol=RTOL, atol=ATOL, **extra)
    kw.setdefault("error_estimate", False)  # the comparison needs the values only
    kw.update(case)
    return simulate(method="reference", **kw), simulate(method="fast", **kw)


def _normalised(a, b, scale):
    # Global-error budget: the local error per step is controlled to 1 (in units of
    # atol + rtol|y|) and accumulates over the O(10..1000) steps, amplified by the snap's
    # instability; the two paths also take different steps after the snap (the reference path
    # restarts there). Measured maxima on this grid: 2.1 for max|psi_A|, 4e-5 for t_snap; the
    # bound 50 leaves room for other platforms' round-off and still rejects any real
    # discrepancy (a wrong protocol, window or root gives >= 1e4).
    return abs(a - b) / (ATOL + RTOL * abs(scale))


@pytest.mark.parametrize("case", GRID, ids=lambda c: ",".join(f"{k}={v}" for k, v in c.items()))
def test_fast_agrees_with_reference_on_hard_cases(case):
    ref, fast = _both(case)
    assert _normalised(fast.max_abs_psi_a, ref.max_abs_psi_a, ref.max_abs_psi_a) < 50
    assert _normalised(fast.t_snap_natural, ref.t_snap_natural, ref.t_snap_natural) < 50
    assert _normalised(fast.mu_snap, ref.mu_snap, 1.0) < 50
    if ref.t_max > 0:
        # The location of a maximum is only determined to sqrt of the value's error.
        assert abs(fast.t_max - ref.t_max) < 1e-4 * max(1.0, ref.t_max)
    if fast.amplification is not None:
        assert fast.amplification == fast.max_abs_psi_a / fast.experiment.psi_a0


@pytest.fixture(scope="module")
def rate_c():
    return critical_rate()  # the default protocol and mu0 = 0.35, rate per t_osc


@pytest.mark.parametrize("rel", [-1e-6, 1e-6])
def test_fast_agrees_with_reference_near_critical_rate(rate_c, rel):
    case = dict(
        rate=rate_c.rate * (1 + rel), dalpha=1e-3, gamma=1.0, protocol=rate_c.experiment.protocol
    )
    ref, fast = _both(case)
    assert _normalised(fast.max_abs_psi_a, ref.max_abs_psi_a, ref.max_abs_psi_a) < 50


def test_min_f_changes_sign_at_the_critical_rate(rate_c):
    # Independent check of the critical rate: the compiled path's own min of
    # f = b1 - b2 mu + b3 psi_S^2 over the trajectory is > 0 just above |mu_dot|_c and < 0 just
    # below (relative offset 1e-6; d f_min / d rate is O(1), so |f_min| ~ 1e-7 there, far
    # above the 1e-12 integration error at rtol 1e-12).
    start = rate_c.experiment
    exp = Experiment(rate=rate_c.rate, mu0=start.mu0, protocol=start.protocol)
    y0 = exp.y0
    fmins = []
    for rel in (-1e-6, 1e-6):
        near = exp.replace(rate=exp.rate * (1 + rel), rtol=1e-12, atol=1e-14)
        out = run_fast(near, y0=y0)  # the start of the critical rate
        fmins.append(out["f_min"])
    assert fmins[0] < 0 < fmins[1], fmins


def test_perfect_truss_keeps_psi_a_identically_zero():
    # delta alpha = 0 and psi_a0 = 0: psi_A = 0 is invariant, exactly (the rhs of psi_A is
    # proportional to psi_A and delta alpha).
    r = simulate(0.3, dalpha=0.0, psi_a0=0.0, method="fast")
    assert r.max_abs_psi_a == 0.0


def test_sign_of_imperfection_flips_psi_a():
    # Symmetry psi_A -> -psi_A with delta alpha -> -delta alpha: exact in the equations, and the
    # integrator takes the same steps (the error norm uses |y|), so bitwise equal magnitudes.
    exp_p = Experiment(rate=0.3, dalpha=1e-2)
    exp_m = Experiment(rate=0.3, dalpha=-1e-2)
    outs = [run_fast(exp) for exp in (exp_p, exp_m)]
    assert outs[0]["max_abs_psi_a"] == outs[1]["max_abs_psi_a"]
    assert outs[0]["psi_a_at_max"] == -outs[1]["psi_a_at_max"]


def test_batch_equals_serial_exactly_on_the_truss(rng):
    exp = Experiment(
        rate=0.2, time_unit="natural", dalpha=1e-3, psi_a0=1e-3, window="through-snap", rtol=1e-9
    )
    rates = rng.uniform(0.02, 0.3, 40)  # per natural time
    phases = rng.uniform(0, 2 * np.pi, 40)
    batch = run_fast_batch(exp, rate=rates, phase=phases, n_threads=2)
    for i in (0, 17, 39):
        one = run_fast(exp.replace(rate=rates[i], phase=phases[i]))
        for key in ("max_abs_psi_a", "t_snap", "t_max", "f_min", "nstep", "nfev"):
            assert batch[key][i] == one[key], key
        np.testing.assert_array_equal(batch["y_final"][i], one["y_final"])


def test_batch_of_different_experiments_equals_each_run_alone():
    # One batch over experiments that differ in the imperfection, the precursor and the start
    # (one experiment object per case, or shared by several cases), against each case run by
    # itself: the same steps, so bitwise equal values.
    base = Experiment(rate=0.3, mu0=0.4, protocol="slow-manifold", window="through-snap")
    exps = [
        base.replace(dalpha=1e-3),
        base.replace(dalpha=-2e-3, psi_a0=1e-3, phase=0.5),
        base.replace(mu0=0.5, dalpha=1e-3, psi_a0=5e-3, phase=2.0),
    ]
    cases = [exps[0], exps[1], exps[2], exps[1]]
    rates = np.array([0.3, 0.3, 1.0, 2.0])
    batch = run_fast_batch(cases, rate=rates, n_threads=2)
    for i, e in enumerate(cases):
        one = run_fast(e.replace(rate=rates[i]))
        for key in ("max_abs_psi_a", "t_snap", "mu_snap", "t_max", "f_min", "nfev"):
            assert batch[key][i] == one[key], (i, key)
        np.testing.assert_array_equal(batch["y_final"][i], one["y_final"])
    with pytest.raises(ParameterError, match="share their rtol"):
        run_fast_batch([base, base.replace(rtol=1e-9)])
    with pytest.raises(ParameterError, match="one entry per case"):
        run_fast_batch(exps, rate=[0.1, 0.2])
    with pytest.raises(ParameterError, match="rate is required"):
        run_fast_batch(base.replace(rate=None))


def test_exact_model_fast_path_matches_solve_ivp_on_generated_rhs():
    # The exact truss (8 states) through the compiled path vs SciPy DOP853 on the generated
    # Python rhs, with mu(t) of the rest protocol, on a fixed window [0, 3] (natural time):
    # the final states agree to the global error of rtol 1e-11 (1e-8 absolute: the masses'
    # coordinates are O(1) and the velocities O(1/alpha)).
    from scipy.integrate import solve_ivp

    mod = _gen("exact")
    alpha, mu0, r = 0.05, 0.35, 0.05
    p = np.array([mu0, 1e-2, alpha, 0.11, 0.655])
    y0 = np.asarray(mod.from_reduced(np.array([-1.2, 0.01, 0.0, 0.0]), *p), dtype=float)
    exp = Experiment(
        rate=r,
        time_unit="natural",
        mu0=mu0,
        dalpha=1e-2,
        model="exact",
        alpha=alpha,
        beta=0.11,
        l0c=0.655,
        window=(0.0, 3.0),
        rtol=1e-11,
        atol=1e-13,
    )
    assert np.array_equal(exp.params(mu0), p)
    out = run_fast(exp, y0=y0)  # a window pair: no snap required
    sol = solve_ivp(
        lambda t, y: mod.rhs(t, y, mu0 - r * t, *p[1:]),
        (0.0, 3.0),
        y0,
        method="DOP853",
        rtol=1e-11,
        atol=1e-13,
    )
    np.testing.assert_allclose(out["y_final"], sol.y[:, -1], rtol=1e-8, atol=1e-8)


@pytest.mark.parametrize(
    ("kw", "match"),
    [
        ({"rate": 0.0}, "rate"),
        ({"rate": -0.1}, "rate"),
        ({"t_end": 0.0}, "t_end"),
        ({"rtol": 1.0}, "rtol"),
        ({"rtol": 0.0}, "rtol"),
        ({"atol": -1.0}, "atol"),
        ({"window": (2.0, 1.0)}, "window"),
        ({"window": "sideways"}, "window"),
        ({"protocol": "jump"}, "protocol"),
        ({"protocol": "ramp", "t_ramp": 0.0}, "t_ramp"),
    ],
)
def test_bad_input_raises_parameter_error(kw, match):
    # the experiment's fields are checked by the experiment, t_end (not one) by the fast path
    kw = dict(kw)
    run = {"t_end": kw.pop("t_end")} if "t_end" in kw else {}
    with pytest.raises(ParameterError, match=match):
        _integrate_fast(Experiment(rate=0.3).replace(**kw), **run)


def test_non_finite_state_and_unknown_model_are_errors():
    exp = Experiment(rate=0.3)
    y0 = np.array(exp.y0, dtype=float)
    y0[2] = np.inf
    with pytest.raises(ParameterError, match="finite"):
        run_fast(exp, y0=y0)
    with pytest.raises(ParameterError, match="model"):
        run_fast(exp.replace(model="cubic"), y0=y0)


def test_no_snap_is_an_error_not_a_silent_result():
    # t_end (natural time) before the snap: an error, not a result with NaN in it.
    exp = Experiment(rate=0.3)
    with pytest.raises(RuntimeError, match="no snap"):
        _integrate_fast(exp, t_end=1.0)
    out = _integrate_fast(exp, t_end=1.0, require_snap=False)
    assert not out["snapped"] and np.isnan(out["t_snap"]) and out["t_final"] == 1.0


@pytest.mark.parametrize("window", ["through-snap", "first-stroke"])
def test_named_windows_extend_past_t_end(window):
    # t_end only bounds the search for the snap: with t_end just after the snap the
    # through-snap window still ends one t_osc after it, and the first stroke at its end, as
    # in the reference path (whose second segment runs there).
    exp = Experiment(rate=3.0, dalpha=1e-3, psi_a0=1e-3, window=window)
    full = run_fast(exp)
    t_snap = full["t_snap"]
    out = _integrate_fast(exp, t_end=t_snap + 0.1)
    assert out["t_snap"] == t_snap
    if window == "through-snap":
        assert out["t_final"] == t_snap + exp.t_osc
    else:
        assert out["t_final"] > t_snap + 0.1
        assert out["t_final"] == full["t_final"]
    assert out["window_end"] == out["t_final"]


def test_fast_trajectory_matches_reference_dense_output():
    # The step points returned by the fast path lie on the reference path's dense solution,
    # within the tolerance-normalised budget of _normalised (per component, scaled by the
    # component's magnitude over the trajectory).
    from truss.dynamics._reference import integrate

    exp = Experiment(rate=0.1, dalpha=1e-3, psi_a0=1e-3, phase=0.4, rtol=RTOL, atol=ATOL)
    out = run_fast(exp, trajectory=True)
    ref = integrate(exp, exp.y0)(out["t"])
    scale = np.abs(ref).max(axis=1, keepdims=True)
    err = np.abs(out["y"] - ref) / (ATOL + RTOL * scale)
    assert out["t"][-1] == out["window_end"]
    assert err.max() < 50, err.max()


def test_error_in_max_psi_a_is_proportional_to_the_tolerance():
    # Error-vs-tolerance check of the compiled path on the truss itself: the relative error of
    # max|psi_A| (interior maximum: rate 0.05 per t_osc, phase 0.7) against a converged run
    # (rtol 1e-13) stays below 10 rtol for rtol = 1e-7 .. 1e-11 (measured: 0.2 .. 2.5 rtol;
    # DOP853's global error is not monotonic in rtol, so only a bound is meaningful), and the
    # tightest tolerance is 1e3 times more accurate than the loosest.
    exp = Experiment(rate=0.05, dalpha=1e-3, psi_a0=1e-3, phase=0.7)
    ref = run_fast(exp.replace(rtol=1e-13, atol=1e-16))
    assert 0 < ref["t_max"] < ref["t_snap"]  # an interior extremum, not an end point
    errs = []
    for rtol in (1e-7, 1e-9, 1e-11):
        out = run_fast(exp.replace(rtol=rtol, atol=1e-3 * rtol))
        errs.append(abs(out["max_abs_psi_a"] - ref["max_abs_psi_a"]) / ref["max_abs_psi_a"])
        assert errs[-1] < 10 * rtol, (rtol, errs[-1])
    assert errs[-1] < 1e-3 * errs[0]


@pytest.mark.parametrize("phase", [0.0, 1.0, 2.5])
def test_agreement_at_loose_tolerance_with_many_oscillations(phase):
    # rtol 1e-6 takes the longest steps relative to the psi_A oscillation (several periods
    # before the snap at 0.02 per t_osc, psi_a0 = 0.1). A missed or spurious extremum would
    # show as an O(1) relative difference; the measured normalised difference is 0.4 .. 0.6.
    kw = dict(rate=0.02, dalpha=1e-3, psi_a0=0.1, phase=phase, rtol=1e-6, atol=1e-9)
    kw["error_estimate"] = False
    ref, fast = simulate(**kw), simulate(method="fast", **kw)
    err = abs(fast.max_abs_psi_a - ref.max_abs_psi_a) / (1e-9 + 1e-6 * ref.max_abs_psi_a)
    assert err < 50, err
