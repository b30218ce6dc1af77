"""Physical parameter ranges and computation budgets: every case of the fuzz corpus either
computes a finite result or raises ParameterError naming the parameter.

No wall time is measured: each test runs under the suite's hang guard (``hang_guard`` in
tests/conftest.py, which interrupts a test still running after 600 s); how long a case takes
depends on the load of the machine and is not asserted.
"""

import math

import numpy as np
import pytest

from truss import ParameterError, statics, sweeps
from truss.cli import main
from truss.dynamics import Experiment, critical_rate, simulate
from truss.scenes import load_scene

pytestmark = pytest.mark.usefixtures("hang_guard")


def _raises(name, fn):
    """``fn()`` raises ParameterError whose message names ``name``."""
    with pytest.raises(ParameterError) as info:
        fn()
    assert name in str(info.value), str(info.value)
    return str(info.value)


def _cli_error(capsys, argv):
    """Run the CLI; return its one-line error (it must fail without a traceback)."""
    try:
        code = main(argv)
    except SystemExit as exc:
        code = exc.code
    assert code not in (0, None)
    err = capsys.readouterr().err.strip()
    assert "Traceback" not in err
    assert len(err.splitlines()) == 1, err
    return err


# ----------------------------------------------------------------------------- API ranges
@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        (dict(rate=1e-320), "rate"),
        (dict(rate=1e308), "rate"),
        (dict(rate=1e308, method="fast"), "rate"),
        (dict(rate=0.05, t_osc=1e308), "t_osc"),
        (dict(rate=0.05, t_osc=1e-320), "t_osc"),
        (dict(rate=0.05, psi_a0=1e308), "psi_a0"),
        (dict(rate=0.05, dalpha=1e308), "dalpha"),
        (dict(rate=0.05, protocol="ramp", t_ramp=1e308), "t_ramp"),
        (dict(rate=0.05, window=(0, 1e308)), "window end"),
        (dict(rate=0.05, mu0=100), "mu0"),
        (dict(rate=0.05, beta=1e308), "beta"),
        (dict(rate=0.05, beta=5.0), "beta"),
        (dict(rate=0.05, beta=1e-320), "beta"),
        (dict(rate=0.05, atol=1e-320), "atol"),
        (dict(rate=0.05, l0c=1e-320), "l0c"),
        (dict(rate=0.05, l0c=100.0), "l0c"),
    ],
)
def test_out_of_range_experiment_names_the_parameter(kwargs, name):
    msg = _raises(name, lambda: Experiment(**kwargs))
    if name in ("beta", "l0c"):
        assert "mu0" not in msg and "mu*" not in msg  # not blamed on the derived limit


def test_rate_range_in_natural_time_follows_t_osc():
    Experiment(rate=1e3 / 9.477, time_unit="natural")
    _raises("rate", lambda: Experiment(rate=2e3 / 9.477, time_unit="natural"))


def test_in_range_extremes_compute_finite_results():
    fast = simulate(1e3, dalpha=1e-3, error_estimate=False)
    assert math.isfinite(fast.max_abs_psi_a)
    corner = simulate(0.05, beta=1.0, l0c=0.05, mu0=2.0, dalpha=0.5, psi_a0=10, method="fast")
    assert math.isfinite(corner.max_abs_psi_a)


def test_derived_start_limit_names_what_to_change():
    msg = _raises("mu0", lambda: Experiment(rate=0.05, beta=1.0))
    assert "beta" in msg and "l0c" in msg


def test_window_below_the_bound_is_accepted():
    exp = Experiment(rate=0.2, window=(0, 30))
    assert exp.window == (0.0, 30.0)


@pytest.mark.parametrize(
    ("call", "name"),
    [
        (lambda: statics.critical_points(l0c=1e-320), "l0c"),
        (lambda: statics.critical_points(beta=1e308), "beta"),
        (lambda: statics.oscillation_periods(1e308), "mu"),
        (lambda: statics.equilibrium(0.3, dalpha=1e308), "dalpha"),
        (lambda: statics.imperfect_fold(1e308), "dalpha"),
    ],
)
def test_statics_ranges(call, name):
    _raises(name, call)


# ----------------------------------------------------------------------------- critical rate
@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        (dict(mu0=100), "mu0"),
        (dict(bracket=(1e-9, 1e-8)), "bracket"),
        (dict(bracket=(1.0, 0.1)), "bracket"),
        (dict(bracket=(0.1,)), "bracket"),
        (dict(xtol=0), "xtol"),
        (dict(rate_range=(1e-9, 1.0)), "rate_range"),
    ],
)
def test_critical_rate_arguments(kwargs, name):
    _raises(name, lambda: critical_rate(**kwargs))


def test_critical_rate_close_to_mu_c():
    # the protocol-free rate computes; the slow-manifold start finds f < 0 at every rate of the
    # default search range, and says that mu0 is too close to mu_c
    cr = critical_rate(mu0=0.2494)
    assert math.isfinite(cr.rate) and cr.rate > 0
    msg = _raises("mu0", lambda: critical_rate(mu0=0.2494, protocol="slow-manifold"))
    assert "mu_c" in msg and "too close" in msg


# ----------------------------------------------------------------------------- budgets
def test_reference_integration_budget(monkeypatch):
    from truss.dynamics import _reference

    monkeypatch.setattr(_reference, "RHS_BUDGET_BASE", 50)
    monkeypatch.setattr(_reference, "RHS_BUDGET_PER_TIME", 0.0)
    with pytest.raises(RuntimeError, match="budget") as info:
        simulate(0.05, dalpha=1e-3, error_estimate=False)
    assert "\n" not in str(info.value)


def test_reference_budget_leaves_results_unchanged():
    a = simulate(0.2, dalpha=1e-3, error_estimate=False)
    b = simulate(0.2, dalpha=1e-3, error_estimate=False, method="fast")
    assert a.max_abs_psi_a == pytest.approx(b.max_abs_psi_a, rel=1e-6)


# ----------------------------------------------------------------------------- rod
def test_rod_coarse_mesh_names_n_nodes():
    from truss import rod

    coarse = rod.ArchSpec(alpha=0.1, n_nodes=11)
    for fn in (rod.fold_mu, rod.critical_mu):
        _raises("n_nodes", lambda fn=fn: fn(coarse))
    _raises("n_nodes", lambda: rod.arch_equilibrium(coarse, 0.28))
    # 21 nodes: the static solve fails at mu = 0.3 but the branch exists there
    mid = rod.ArchSpec(alpha=0.1, n_nodes=21)
    fold = rod.fold_mu(mid)
    assert 0.247 < fold < 0.3
    assert fold < rod.critical_mu(mid) < 0.3


def test_rod_protocol_ranges():
    from truss import rod

    _raises("t_ramp", lambda: rod.Protocol(t_ramp=1e308))
    _raises("rate", lambda: rod.Protocol(rate=1e-320))


# ----------------------------------------------------------------------------- asymptotics
def test_asymptotics_tau_i_cap():
    from asymptotics import CriticalSolution

    _raises("tau_i", lambda: CriticalSolution(0.385, 200.0))
    CriticalSolution(0.385, 30.0)


def test_sweep_rejects_text():
    _raises("rate", lambda: sweeps.sweep("abc"))


# ----------------------------------------------------------------------------- CLI
@pytest.mark.parametrize(
    ("argv", "name"),
    [
        (["simulate", "--rate", "1e-320"], "--rate"),
        (["simulate", "--rate", "1e308"], "--rate"),
        (["simulate", "--rate", "1e308", "--method", "fast"], "--rate"),
        (["simulate", "--rate", "0.05", "--t-osc", "1e308"], "--t-osc"),
        (["simulate", "--rate", "0.05", "--t-osc", "1e-320"], "--t-osc"),
        (["simulate", "--rate", "0.05", "--psi-a0", "1e308"], "--psi-a0"),
        (["simulate", "--rate", "0.05", "--psi-a0", "2000"], "--psi-a0"),
        (["simulate", "--rate", "0.05", "--dalpha", "1e308"], "--dalpha"),
        (["simulate", "--rate", "0.05", "--protocol", "ramp", "--t-ramp", "1e308"], "--t-ramp"),
        (["simulate", "--rate", "0.05", "--beta", "5"], "--beta"),
        (["simulate", "--rate", "0.05", "--l0c", "100"], "--l0c"),
        (["critical-rate", "--mu0", "100"], "--mu0"),
        (["critical-rate", "--l0c", "1e-320"], "--l0c"),
        (["rod", "--t-ramp", "1e308"], "t_ramp"),
        (["asymptotics", "--tau-i", "200"], "--tau-i"),
        (["asymptotics", "--tau-i", "4", "--beta", "1e308"], "--beta"),
        (["derive", "--l0c", "1e-320"], "--l0c"),
        (["statics", "--l0c", "1e-320"], "--l0c"),
        (["statics", "--beta", "1e308"], "--beta"),
        (["statics", "--mu", "1e308"], "--mu"),
        (["statics", "--dalpha", "1e308"], "--dalpha"),
    ],
)
def test_cli_errors_name_the_option(capsys, argv, name):
    err = _cli_error(capsys, argv)
    assert name in err, err
    if name in ("--beta", "--l0c"):
        assert "mu0" not in err


def test_cli_check_rod_coarse_mesh_runs(capsys):
    assert main(["check-rod", "--nodes", "21", "--dt", "0.01"]) == 0


# ----------------------------------------------------------------------------- scenes
SCENE_CASES = [
    ('[asymptotics]\nmu0 = "0.3"\n', "asymptotics.mu0"),
    ("[dynamics]\ngamma = [0.0, 1.0, 1.0]\n", "dynamics.gamma"),
    ("[asymptotics]\ngammas = [0.5, 0.5]\n", "asymptotics.gammas"),
    ("[dynamics]\nenabled = false\nno_such_key = 1\n", "dynamics.no_such_key"),
    ('[rod]\nenabled = false\nmu0 = "0.3"\n', "rod.mu0"),
    ("[model]\nbeta = 5.0\n", "model.beta"),
    ('[model]\nl0c = "0.655"\n', "model.l0c"),
    ("[model]\nt_osc = 1e308\n", "model.t_osc"),
]


@pytest.mark.parametrize(("text", "name"), SCENE_CASES)
def test_scene_gaps_rejected(tmp_path, text, name):
    path = tmp_path / "bad.toml"
    path.write_text(text, encoding="utf-8")
    _raises(name, lambda: load_scene(path))


def test_shipped_scenes_still_load():
    from truss.scenes import shipped_scenes

    for name in shipped_scenes():
        scene = load_scene(name)
        assert np.isfinite(scene.model["beta"])
