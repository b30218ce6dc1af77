"""The rod's error-controlled mode: its estimates bound the actual errors; readable results."""

import dataclasses
import json
import re
import subprocess
import sys
import warnings

import numpy as np
import pytest

from truss import ParameterError
from truss.rod import ArchSpec, Protocol, RodWarning, run
from truss.rod import _run as rod_run
from truss.rod._measure import disagreement, ripple_period
from truss.rod._ripple import unresolved_term

CLI = "import sys; from truss.cli import main; sys.exit(main())"
#: A precursor pulse at 0.5 per t*: the case where the default Δt is least accurate.
PULSED = dict(rate=0.5, force=2.0, force_duration=0.5, t_hold=0.8, window="snap")


@pytest.fixture(scope="module")
def controlled():
    return run(ArchSpec(n_nodes=81, dalpha=0.01), Protocol(**PULSED), accuracy=0.01)


SUDDEN = dict(rate=0.1, window="snap")  # sudden start: high modes, a ripple on θ
RAMPED = dict(rate=0.1, t_ramp=1.0, window="snap")  # smooth start: clean second order


@pytest.mark.parametrize("case", ["pulsed", "sudden", "ramped"])
def test_time_error_estimate_bounds_the_actual_error(case, controlled):
    if case == "pulsed":
        r = controlled
    else:
        kw = SUDDEN if case == "sudden" else RAMPED
        r = run(ArchSpec(n_nodes=81, dalpha=0.01), Protocol(**kw), accuracy=0.01)
    e = r.errors
    assert e["met"] is True and e["accuracy"] == 0.01
    assert e["time"]["theta_max"] <= 0.01 * r.theta_max
    # against a run with an eight times smaller step (its own error is ~64x smaller)
    ref = run(r.arch, dataclasses.replace(r.protocol, dt=e["dt"] / 8))
    for k in ("theta_max", "growth", "amplification"):
        if getattr(r, k) is None:  # 𝒜 without a pulse
            assert getattr(ref, k) is None and e["time"][k] is None
            continue
        assert abs(getattr(r, k) - getattr(ref, k)) <= e["time"][k], k
    assert e["dt"] < Protocol().dt  # the controller refined the default step


def test_mesh_error_estimate_bounds_the_actual_error():
    # 61 nodes with the Richardson estimate from 31; reference 121 nodes (ℓ halved again)
    arch = ArchSpec(n_nodes=61, dalpha=0.01)
    proto = Protocol(**{**PULSED, "dt": 0.0025})
    r = run(arch, proto, mesh_error=True)
    ref = run(dataclasses.replace(arch, n_nodes=121), proto)
    e = r.errors["mesh"]
    assert r.errors["time"] is None and r.errors["met"] is None
    for k in ("theta_max", "mu_snap"):
        assert abs(getattr(r, k) - getattr(ref, k)) <= e[k], k
    assert r.errors["total"]["theta_max"] == pytest.approx(e["theta_max"])


def test_unloading_run_has_no_amplification_without_a_precursor():
    r = run(ArchSpec(n_nodes=31, dalpha=1e-3), Protocol(rate=0.5))
    assert r.amplification is None
    assert "no precursor pulse" in r.amplification_note
    assert r.summary()["amplification"] is None
    pulsed = run(ArchSpec(n_nodes=31, dalpha=1e-3), Protocol(rate=0.5, force=1.0))
    assert pulsed.amplification == pytest.approx(pulsed.theta_max / pulsed.theta_osc)
    assert pulsed.amplification_note == ""


def test_result_repr_is_short_and_has_no_arrays(controlled):
    text = repr(controlled)
    assert len(text.splitlines()) <= 10 and "array" not in text and len(text) < 1200
    assert "theta_max" in text and "±" in text and "t*" in text


def test_bad_accuracy_is_rejected():
    arch, proto = ArchSpec(n_nodes=31), Protocol()
    for bad in (0.0, -1.0, 0.9, float("nan")):
        with pytest.raises(ParameterError, match="accuracy"):
            run(arch, proto, accuracy=bad)
    with pytest.raises(ParameterError, match="mesh_error needs n_nodes >= 41"):
        run(ArchSpec(n_nodes=31), proto, mesh_error=True)


def _cli(*args):
    return subprocess.run(
        [sys.executable, "-c", CLI, "rod", *args], capture_output=True, text=True, timeout=600
    )


def test_cli_exposes_hold_force_start_and_accuracy(capsys):
    args = ["--nodes", "41", "--rate", "0.5", "--dalpha", "0.01", "--force", "2"]
    args += ["--force-start", "0.1", "--t-hold", "0.9", "--window", "snap", "--json"]
    p = _cli(*args, "--accuracy", "0.05", "--mesh-error")
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    proto = Protocol(rate=0.5, force=2.0, force_start=0.1, t_hold=0.9, window="snap")
    want = run(ArchSpec(n_nodes=41, dalpha=0.01), proto, accuracy=0.05, mesh_error=True)
    assert out["theta_max"] == pytest.approx(want.theta_max, rel=1e-12)
    assert out["errors"]["total"]["theta_max"] == pytest.approx(
        want.errors["total"]["theta_max"], rel=1e-12
    )
    from truss.cli import main

    with pytest.raises(SystemExit) as stop:  # argparse's usage error
        main(["rod", "--accuracy", "2"])
    assert stop.value.code == 2
    err = capsys.readouterr().err
    assert "--accuracy" in err and "(0, 0.5]" in err and "Traceback" not in err


#: The paper's arch (α = 0.1, δα̂ = 1e-3; 101 nodes and μ0 = 0.35 are the dataclasses' defaults).
PAPER = dict(alpha=0.1, dalpha=1e-3)
#: Where 1e-2 and 1e-3 are reachable from the default step: a ramped start at 0.05 per t* (the
#: snap window) and a sudden start at 1 per t* (θ_max is then the initial state's angle).
REACHABLE = {
    "ramped-0.05": dict(rate=0.05, t_ramp=1.0, window="snap"),
    "sudden-1": dict(rate=1.0),
}


def _count_runs(monkeypatch):
    """The core runs :func:`run` makes, in order (wraps ``truss.rod._run._run_once``)."""
    made = []
    orig = rod_run._run_once

    def counted(arch, protocol, record_every):
        res = orig(arch, protocol, record_every)
        made.append(res)
        return res

    monkeypatch.setattr(rod_run, "_run_once", counted)
    return made


@pytest.mark.parametrize("case", sorted(REACHABLE))
def test_targets_are_met_on_the_papers_arch_cheaply_and_bound_a_refined_run(case, monkeypatch):
    arch, proto = ArchSpec(**PAPER), Protocol(**REACHABLE[case])
    made = _count_runs(monkeypatch)
    with warnings.catch_warnings():  # 1 per t* snaps past mu = 0: warned, not the point here
        warnings.simplefilter("ignore", RodWarning)
        results = {acc: run(arch, proto, accuracy=acc, mesh_error=True) for acc in (1e-2, 1e-3)}
        monkeypatch.undo()
        refs = {}
        for acc, r in results.items():
            e = r.errors
            assert e["met"] is True and e["time"]["theta_max"] <= acc * r.theta_max
            if e["dt"] not in refs:  # twice the nodes and a quarter of the step; the step alone
                p = dataclasses.replace(r.protocol, dt=e["dt"] / 4)
                refs[e["dt"]] = (run(dataclasses.replace(arch, n_nodes=201), p), run(arch, p))
            ref, ref_time = refs[e["dt"]]
            assert abs(r.theta_max - ref.theta_max) <= e["total"]["theta_max"]
            assert abs(r.theta_max - ref_time.theta_max) <= e["time"]["theta_max"]
    # cost: the time-step runs on the arch's own mesh, in steps, against the default run's
    steps = [m.stats["steps"] for m in made if m.arch.n_nodes == arch.n_nodes]
    default = made[0]
    assert default.protocol.dt == proto.dt and default.arch == arch
    assert sum(steps) <= 8 * 2 * default.stats["steps"]  # both targets: at most 8 times each


def test_a_target_below_the_floor_is_refused_before_the_expensive_halvings(monkeypatch):
    # a sudden start on the paper's arch at 0.1 per t*: the bending modes' ripple on θ near its
    # maximum is not resolved in phase at the controller's steps (Δt = 0.005 t* to Δt/8)
    arch, proto = ArchSpec(**PAPER), Protocol(rate=0.1, window="snap")
    made = _count_runs(monkeypatch)
    with pytest.raises(ParameterError, match=r"accuracy = 0\.001 is below the floor") as exc:
        run(arch, proto, accuracy=1e-3)
    monkeypatch.undo()
    assert [m.protocol.dt for m in made] == [proto.dt, proto.dt / 2]  # no further halving
    msg = str(exc.value)
    assert "ripple" in msg and "t_ramp" in msg and "accuracy must be in [" in msg
    floor = float(re.search(r"below the floor ([0-9.e+-]+)", msg).group(1))
    assert 1e-3 < floor < 1e-2
    # the refusal is right: the controller's last halving (Δt/4 → Δt/8) does not reach 1e-3,
    # and the floor stated is what it reaches, to a factor of 2
    last = run(arch, dataclasses.replace(proto, dt=proto.dt / 4), accuracy=0.5)
    reached = last.errors["time"]["theta_max"] / last.theta_max
    assert reached > 1e-3 and floor / 2 <= reached <= 2 * floor
    # a target above the floor is not refused, and met
    assert run(arch, proto, accuracy=1e-2).errors["met"] is True


def test_ripple_part_of_the_estimate_converges_with_the_step():
    # after a ramped start the ripple's phase is resolved: the estimate falls at second order
    # with the step, below the ripple's own size (which it used to stay at twice of)
    arch, base = ArchSpec(**PAPER), Protocol(**REACHABLE["ramped-0.05"])
    est = []
    for dt in (base.dt, base.dt / 2):
        e = run(arch, dataclasses.replace(base, dt=dt), accuracy=0.5).errors["time"]
        est.append(e["theta_max"])
    assert est[0] / est[1] > 3.0  # order 2: a factor 4 per halving
    assert est[1] < e["ripple_theta"]


def test_ripple_measures_against_closed_forms():
    t = np.linspace(0.0, 1.0, 20001)
    slow = 1e-2 * (1.0 - 4.0 * (t - 0.5) ** 2)
    amp, period = 1e-4, 0.03
    a = slow + amp * np.sin(2 * np.pi * t / period)
    for phi in (0.1, 1.0, np.pi):  # two ripples a phase φ apart differ by 2A|sin(φ/2)|
        b = slow + amp * np.sin(2 * np.pi * t / period + phi)
        want = 2 * amp * abs(np.sin(phi / 2))
        assert disagreement(t, a, t, b, (0.5,), 0.05) == pytest.approx(want, rel=1e-4)
        # at a coarser sampling of a (b interpolated at its samples): the sampled sup is low
        # by up to 1 - cos(pi dt/T) = 1.4e-3
        coarse = disagreement(t[::10], a[::10], t, b, (0.5,), 0.05)
        assert want * (1 - 2e-3) <= coarse <= want
    assert ripple_period(t, a, 0.5, 0.3) == pytest.approx(period, rel=0.05)
    # the unresolved part: 2A (or D) while the runs differ by more than the ripple, 2D below
    assert unresolved_term(amp, 1.5 * amp) == 2 * amp
    assert unresolved_term(amp, 3.0 * amp) == 3.0 * amp
    assert unresolved_term(amp, 0.1 * amp) == pytest.approx(0.2 * amp)
