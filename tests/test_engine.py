"""The model ladder and the accuracy engine (truss.engine).

The error models are checked against fresh measurements at points they were not fitted on
(the reduction error's order in α, the linear model's bound), the choices against what the
error models predict, and every shipped scene's result against the next rung up or an
independent integrator, within the error estimate the engine reports.
"""

import json
import math
import os
import re
import subprocess
import sys

import numpy as np
import pytest

import truss
from truss import _odecore, dynamics, engine, measurement, sections, statics
from truss.constants import BETA, L0C, T_OSC
from truss.dynamics._protocols import T_STOP_EXTRA, t_stop
from truss.engine import (
    AccuracyNotMet,
    PowerLaw,
    Request,
    answer,
    fit_power_law,
    load_error_models,
)
from truss.job import run_scene
from truss.scenes import load_scene, shipped_scenes
from truss.sections import AMPLIFICATION, CRITICAL_POINTS

MODELS = load_error_models()


def _cli(*args):
    code = "import sys; from truss.cli import main; sys.exit(main())"
    env = dict(os.environ)
    if env.get("PYTHONPATH"):
        env["PYTHONPATH"] = os.pathsep.join(
            map(os.path.abspath, env["PYTHONPATH"].split(os.pathsep))
        )
    return subprocess.run(
        [sys.executable, "-c", code, *args], capture_output=True, text=True, env=env
    )


# --------------------------------------------------------------------------- fits
def test_power_law_fit_recovers_an_exact_law_and_bounds_noisy_points(rng):
    x = np.geomspace(1e-3, 1e-1, 9)
    law = fit_power_law(x, 3.0 * x**2, "x")
    assert law.order == pytest.approx(2.0, rel=1e-12)
    assert law.coefficient == pytest.approx(3.0, rel=1e-12)
    assert law.scatter == pytest.approx(1.0, rel=1e-12)
    noisy = 3.0 * x**2 * np.exp(rng.normal(0, 0.3, x.size))
    env = fit_power_law(x, noisy, "x")
    assert np.all(env(x) >= noisy * (1 - 1e-12))  # the envelope bounds every fitted point
    assert env.inverse(float(env(0.01))) == pytest.approx(0.01, rel=1e-12)
    assert PowerLaw.from_dict(env.as_dict()) == env


# --------------------------------------------------------------------------- error models
def test_shipped_reduction_laws_are_second_order_in_alpha():
    # the small-alpha expansion drops O(alpha^2) terms: every fitted order is 2
    for key, law in MODELS.reduction.items():
        assert law.order == pytest.approx(2.0, abs=0.1), key


def test_reduction_error_of_the_critical_points_is_measured_again_off_the_fit_grid():
    cp = statics.critical_points()
    errs = []
    for alpha in (0.07, 0.14):
        ex = statics.exact_critical_points(alpha)
        rel = {
            "mu_c": abs(ex.mu_c - cp.mu_c) / cp.mu_c,
            "mu_star": abs(ex.mu_star - cp.mu_star) / cp.mu_star,
            "t_osc": abs(ex.t_osc - cp.t_osc) / cp.t_osc,
        }
        # the engine's bound (with its safety factor) covers the fresh measurement
        assert MODELS.reduction_error(CRITICAL_POINTS.reduction_keys, alpha) >= max(rel.values())
        errs.append(rel)
    # and the fresh pair has the order two of the expansion
    for key in ("mu_c", "mu_star", "t_osc"):
        order = math.log(errs[1][key] / errs[0][key]) / math.log(2.0)
        assert order == pytest.approx(2.0, abs=0.1), key


@pytest.mark.parametrize("rate, dalpha, gamma", [(0.04, 3e-4, 0.0), (0.3, 3e-3, 1.0)])
def test_linear_model_error_bound_holds_off_the_fit_grid(rate, dalpha, gamma):
    kw = dict(
        rate=rate,
        dalpha=dalpha,
        psi_a0=gamma * dalpha,
        protocol="adiabatic",
        method="fast",
        rtol=1e-11,
        atol=1e-14,
        error_estimate=False,
    )
    lin = dynamics.simulate(truss.Experiment(model="linear", **kw)).max_abs_psi_a
    quart = dynamics.simulate(truss.Experiment(model="quartic", **kw)).max_abs_psi_a
    bound = float(MODELS.linear_error(lin, rate))
    assert math.isfinite(bound)
    assert abs(lin - quart) / quart <= bound


def test_linear_model_is_outside_its_range_at_slow_rates():
    # at 1e-4 per t_osc the linear model's max|psi_A| grows without the cubic saturation
    e = truss.Experiment(
        rate=1e-4, dalpha=1e-3, protocol="adiabatic", method="fast", error_estimate=False
    )
    lin = dynamics.simulate(e).max_abs_psi_a
    quart = dynamics.simulate(e.replace(model="quartic")).max_abs_psi_a
    assert lin > 1e6 and quart < 1.0
    assert np.isinf(MODELS.linear_error(lin, 1e-4))


def test_integration_laws_converge_and_the_plan_meets_its_prediction():
    rows = measurement.measure_work_precision(quick=True, paths=["compiled-DOP853"])
    lin = sorted((r for r in rows if r.model == "linear"), key=lambda r: -r.tolerance)
    errors = [r.error for r in lin]
    assert errors == sorted(errors, reverse=True) and errors[-1] < 1e-3 * errors[0]
    plan = MODELS.plan_integration("linear", 1e-7)
    assert plan.path == "compiled-DOP853"  # the compiled core is the cheapest measured path
    exp = truss.Experiment(**measurement.REFERENCE_EXPERIMENT, method="fast", error_estimate=False)
    ref = dynamics.simulate(exp.replace(rtol=1e-13, atol=1e-16)).max_abs_psi_a
    got = dynamics.simulate(exp.replace(rtol=plan.rtol, atol=1e-3 * plan.rtol)).max_abs_psi_a
    assert abs(got - ref) / ref <= 1e-7


# --------------------------------------------------------------------------- the engine
def _points(att, sub):
    return sections.critical_points_outcome(att, sub, beta=BETA, l0c=L0C)


def test_target_moves_the_critical_points_up_and_down_the_ladder():
    alpha = 0.05
    bound = MODELS.reduction_error(CRITICAL_POINTS.reduction_keys, alpha)
    loose, tight = 3 * bound, bound / 3
    _, ch = answer(Request(CRITICAL_POINTS, target=loose, alpha=alpha), _points)
    assert ch.model == "closed-form" and ch.error_estimate <= loose
    out, ch = answer(Request(CRITICAL_POINTS, target=tight, alpha=alpha, verify=True), _points)
    assert ch.model == "exact" and "closed-form skipped" in ch.reason
    exact = statics.exact_critical_points(alpha)
    assert out.values[0] == exact.mu_c


def test_target_moves_the_amplification_from_linear_to_quartic():
    from truss.sections._dynamics import _curves_outcome

    cfg = sections.SECTIONS["dynamics"].validate(
        {
            "dalpha": [1e-3],
            "gamma": [0.0],
            "nphase": 1,
            "rate_min": 0.05,
            "rate_max": 0.06,
            "n_rates": 2,
        },
        "dynamics",
    )
    tr = {"beta": BETA, "l0c": L0C, "t_osc": T_OSC}
    rates = np.geomspace(0.05, 0.06, 2)

    def compute(att, sub):
        return _curves_outcome(att, sub, rates, cfg, tr)

    lin = compute(engine.Attempt("linear", "fast", None, 1e-10, None), None)
    predicted = float(np.max(MODELS.linear_error(lin.values, rates)))
    _, ch = answer(Request(AMPLIFICATION, target=10 * predicted, verify=True), compute)
    assert ch.model == "linear" and ch.verification["passed"] is True
    assert ch.verification["against"] == "quartic"
    _, ch = answer(Request(AMPLIFICATION, target=predicted / 10), compute)
    assert ch.model == "quartic" and ch.meets_target


def test_a_target_no_rung_meets_fails_naming_quantity_and_target(tmp_path):
    # the critical rate has no exact-truss solver: at alpha = 0.05 its reduction error bound
    # (about 2 x 4 alpha^2) cannot meet 1e-3
    text = (
        '[scene]\nname = "too-tight"\naccuracy = 1e-3\n[model]\nalpha = 0.05\n'
        '[dynamics]\nquantities = ["critical_rate"]\n'
        "[asymptotics]\nenabled = false\n[rod]\nenabled = false\n"
    )
    path = tmp_path / "too-tight.toml"
    path.write_text(text)
    with pytest.raises(AccuracyNotMet, match=r"critical_rate: .*target 0\.001"):
        run_scene(load_scene(path), tmp_path / "out")
    assert not (tmp_path / "out").exists()
    assert [p.name for p in tmp_path.iterdir()] == ["too-tight.toml"]  # nothing half-written
    res = _cli("run", str(path), "--out", str(tmp_path / "out"), "--quiet")
    assert res.returncode == 2 and res.stdout == ""
    assert res.stderr.count("\n") == 1 and "critical_rate" in res.stderr
    assert not (tmp_path / "out").exists()


def test_bad_accuracy_values_name_the_key(tmp_path):
    for text, name in [
        ("[scene]\naccuracy = 0.0\n", "scene.accuracy"),
        ("[scene]\naccuracy = 2.0\n", "scene.accuracy"),
        ("[scene]\nverify = 1\n", "scene.verify"),
        ("[accuracy]\nno_such_quantity = 1e-3\n", "accuracy.no_such_quantity"),
        ("[accuracy]\ncritical_rate = -1\n", "accuracy.critical_rate"),
        ("[model]\nalpha = 1.5\n", "model.alpha"),
        ('[dynamics]\nquantities = ["bogus"]\n', "dynamics.quantities[0]"),
    ]:
        path = tmp_path / "bad.toml"
        path.write_text(text)
        with pytest.raises(
            truss.ParameterError, match=name.replace(".", r"\.").replace("[", r"\[")
        ):
            load_scene(path)


def test_statics_only_scene_builds_nothing_it_does_not_need(tmp_path):
    text = (
        '[scene]\nname = "s"\naccuracy = 1e-3\n[model]\nalpha = 0.3\n'
        "[dynamics]\nenabled = false\n[asymptotics]\nenabled = false\n[rod]\nenabled = false\n"
    )
    (tmp_path / "s.toml").write_text(text)
    code = (
        "import sys, json\nimport scipy.integrate\n"
        "def refuse(*a, **k):\n    raise AssertionError('integrated')\n"
        "scipy.integrate.solve_ivp = refuse\n"
        "import truss.dynamics._reference as ref\nref.solve_ivp = refuse\n"
        "from truss.scenes import load_scene\nfrom truss.job import run_scene\n"
        f"s = run_scene(load_scene({str(tmp_path / 's.toml')!r}), {str(tmp_path / 'out')!r})\n"
        "print(json.dumps({'choices': s['choices'], 'modules': sorted(m for m in sys.modules "
        "if m in ('sympy', 'truss._odecore', 'truss._rodcore', 'distributed'))}))\n"
    )
    env = dict(os.environ)
    if env.get("PYTHONPATH"):
        env["PYTHONPATH"] = os.pathsep.join(map(os.path.abspath, env["PYTHONPATH"].split(":")))
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
    assert res.returncode == 0, res.stderr
    out = json.loads(res.stdout)
    # no SymPy derivation (the generated code is cached), no compiled core, no rod, no Dask
    assert out["modules"] == []
    (choice,) = out["choices"]
    assert choice["model"] == "exact" and choice["method"] == "continuation"


# --------------------------------------------------------------------------- shipped scenes
#: The rung each shipped hard case must end on, and why (from the error models).
EXPECTED = {
    # max|psi_A| ~ 1e-3 at the critical rate: the linear bound ~ 6 m^1.9 meets 1e-4
    "hard-near-critical": "linear",
    # max|psi_A| of order one or more: outside the linear model's range (m <= 0.1)
    "hard-slow-0.005": "quartic",
    "hard-slow-1e-4": "quartic",
    "hard-dalpha-0.3": "quartic",
    "hard-gamma-100": "quartic",
    # rates beyond 1 per t_osc: outside the linear model's validated rates
    "hard-fast-100": "quartic",
    # tiny psi_A: the linear model's bound is far below 1e-6
    "hard-dalpha-1e-9": "linear",
    # alpha = 0.3 is beyond the reduced models' measured range (alpha <= 0.1)
    "hard-alpha-0.3": "exact",
    # alpha = 0.1: the reduction error 2 x 3 alpha^2 = 6 % exceeds 1e-3
    "paper": "exact",
}


def test_every_shipped_scene_has_an_expected_choice():
    assert set(shipped_scenes()) - {"default"} == set(EXPECTED)


def _reference_values(summary, scene, outdir):
    """max|psi_A| of the scene's curves from SciPy's DOP853 at rtol 1e-11 (independent of the
    compiled core), in the order of dynamics_amplification.csv."""
    import csv

    cfg = scene.sections["dynamics"]
    model = [c for c in summary["choices"] if c["quantity"] == "amplification"][0]["model"]
    alpha = scene.model["alpha"] if model == "exact" else None
    rows = list(csv.DictReader(open(outdir / "dynamics_amplification.csv")))
    nph = cfg.get("nphase", 8)
    got, ref = [], []
    for row in rows:
        a0 = float(row["psi_a0"])
        phases = np.linspace(0, 2 * np.pi, nph, endpoint=False) if a0 > 0 else [0.0]
        vals = [
            dynamics.simulate(
                truss.Experiment(
                    rate=float(row["rate_per_t_osc"]),
                    dalpha=float(row["dalpha"]),
                    psi_a0=a0,
                    phase=ph,
                    protocol="adiabatic",
                    model=model,
                    alpha=alpha,
                    method="reference",
                    integrator="DOP853",
                    rtol=1e-11,
                    atol=1e-14,
                    error_estimate=False,
                )
            ).max_abs_psi_a
            for ph in phases
        ]
        got.append(float(row["max_abs_psi_a_envelope"]))
        ref.append(max(vals))
    return np.array(got), np.array(ref)


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_shipped_scene_choice_and_its_check(name, tmp_path):
    scene = load_scene(name)
    summary = run_scene(scene, tmp_path / name)
    choices = {(c["section"], c["quantity"]): c for c in summary["choices"]}
    amp = choices[("dynamics", "amplification")]
    assert amp["model"] == EXPECTED[name], amp["reason"]
    for c in summary["choices"]:
        assert c["meets_target"] is True, c
        assert c["error_estimate"] <= c["target"]
        ver = c["verification"]
        assert ver is not None and ver["passed"] is not False, c
        if ver["against"] is not None:  # agreed with the next rung up within its estimate
            assert ver["max_difference"] <= ver["allowed"]
    if name == "paper":
        return  # its exact-truss curves are checked against the reference path in hard-alpha-0.3
    # the values agree with an independent integrator within the reported estimate
    got, ref = _reference_values(summary, scene, tmp_path / name)
    rel = np.abs(got - ref) / ref
    assert np.all(rel <= amp["integration_error"] + 1e-9), (rel, amp)
    if name == "hard-near-critical":  # max|psi_A| is continuous across the critical rate
        assert abs(got[1] - got[0]) / got[0] < 1e-6
    if name == "hard-fast-100":  # the snap comes at large negative mu
        e = truss.Experiment(
            rate=100.0,
            dalpha=1e-3,
            protocol="adiabatic",
            model="quartic",
            method="fast",
            error_estimate=False,
        )
        assert dynamics.simulate(e).mu_snap < -1.0


# --------------------------------------------------------------------------- cheap calls
def test_lean_fast_path_matches_the_full_core_call_bit_for_bit():
    e = truss.Experiment(
        rate=0.05,
        dalpha=1e-3,
        psi_a0=1e-3,
        protocol="adiabatic",
        method="fast",
        error_estimate=False,
    )
    first = dynamics.run_fast(e)
    assert e.fast_arguments is e.fast_arguments  # validated once per experiment
    c = e.coefficients
    # the core called with arguments written out from the experiment's definition
    full = _odecore.run(
        e.model,
        np.array(e.y0),
        np.array(e.params(e.mu0), dtype=float),
        mu0=e.mu0,
        rate=e.rate / T_OSC,
        law="linear",  # the adiabatic start's law: mu = mu0 - r t
        t_end=t_stop(e.mu0, e.rate / T_OSC, "adiabatic"),
        window="first-stroke",
        t_after=T_STOP_EXTRA,
        rtol=1e-10,
        atol=1e-12,
        b1=c["b1"],
        b2=c["b2"],
        b3=c["b3"],
    )
    full["y_final"] = full["y_final"][0]
    for key in ("max_abs_psi_a", "t_max", "t_snap", "f_min", "t_final", "nfev"):
        assert first[key] == full[key], key
    assert np.array_equal(first["y_final"], full["y_final"])


def test_critical_rate_polished_on_the_compiled_core_agrees_with_scipy(monkeypatch):
    fast = dynamics.critical_rate(rtol=1e-10, atol=1e-12, xtol=1e-11)
    from truss.dynamics import _critical

    monkeypatch.setattr(_critical, "available_models", lambda: ())
    ref = dynamics.critical_rate(rtol=1e-10, atol=1e-12, xtol=1e-11)
    assert abs(fast.rate - ref.rate) <= fast.errors["rate"] + ref.errors["rate"]
    assert abs(fast.kappa_t_osc - ref.kappa_t_osc) <= 10 * (
        fast.errors["kappa"] + ref.errors["kappa"]
    )


# --------------------------------------------------------------------------- vmtruss bench
def test_bench_cli_rows_and_convergence(tmp_path):
    res = _cli(
        "bench",
        "--quick",
        "--paths",
        "asymptotic-ode",
        "--json",
        "--plot",
        str(tmp_path / "wp.png"),
    )
    assert res.returncode == 0, res.stderr
    rows = json.loads(res.stdout)["rows"]
    assert {"path", "model", "tolerance", "error", "seconds"} <= set(rows[0])
    rows.sort(key=lambda r: -r["tolerance"])
    # DOP853 on the critical equation against its closed form: error falls with the tolerance
    assert rows[-1]["error"] < 1e-4 * rows[0]["error"]
    assert (tmp_path / "wp.png").stat().st_size > 10_000
    bad = _cli("bench", "--paths", "bogus")
    assert bad.returncode == 2 and "paths" in bad.stderr and bad.stderr.count("\n") == 1


# --------------------------------------------------------------------------- the rod rung
def test_stiff_rod_with_401_nodes_meets_its_requested_accuracy():
    # hard case: 401 nodes of a nearly inextensible rod (extensibility 1e-7), a precursor pulse;
    # the error-controlled mode either meets 1 % on theta_max or refuses it up front, stating
    # the reachable range, in which a target is then met
    import dataclasses

    from truss import rod

    arch = rod.ArchSpec(alpha=0.1, dalpha=0.01, n_nodes=401)
    pr = rod.Protocol(rate=0.5, force=2.0, force_duration=0.5, t_hold=0.8, window="snap")
    target = 0.01
    try:
        r = rod.run(arch, pr, accuracy=target)
    except truss.ParameterError as exc:  # refused up front: it states the reachable range
        m = re.search(r"accuracy must be in \[([0-9.e+-]+), 0\.5\]", str(exc))
        assert m is not None and float(m.group(1)) > target, str(exc)
        target = 1.5 * float(m.group(1))  # a target in the stated range is met
        r = rod.run(arch, pr, accuracy=target)
    e = r.errors
    assert e["met"] is True and e["time"]["theta_max"] <= target * r.theta_max
    ref = rod.run(arch, dataclasses.replace(r.protocol, dt=e["dt"] / 4))
    assert abs(r.theta_max - ref.theta_max) <= e["time"]["theta_max"]


def test_critical_equation_from_tau_i_30_agrees_with_the_ode():
    # hard case: tau_i = 30, the largest start; the closed form needs ~417 working digits
    # (cancellation tau^2 / ln 10); DOP853 on the equation from -30 is an independent check
    from asymptotics import CriticalSolution, solve_dop853, temporal_max

    c = 0.3855
    sol = CriticalSolution(c, 30.0, digits=16, basis="real")
    assert sol.coef_dps >= 16 + math.ceil(30.0**2 / math.log(10))
    m = temporal_max(sol, "phi_da", tau_end=5.0)
    ode = solve_dop853(c, -30.0, float(sol.y0), float(sol.dy0), 5.0, rtol=1e-12, atol=1e-14)
    taus = np.linspace(m.tau - 0.05, m.tau + 0.05, 2001)
    assert np.max(ode.sol(taus)[0]) == pytest.approx(m.value, rel=1e-7)
