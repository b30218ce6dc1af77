"""Honest rod errors: the estimates bound the actual errors against runs refined in the nodes
and the time step, the total names what it leaves out, coarse meshes and snaps past μ = 0 are
flagged, the step has a range, and the rod quantities converge smoothly in the nodes."""

from __future__ import annotations

import dataclasses
import itertools
import json
import subprocess
import sys
import warnings

import pytest

from truss import ParameterError
from truss.rod import (
    DT_MIN,
    VALIDATED_MIN_NODES,
    ArchSpec,
    Protocol,
    RodWarning,
    antisymmetric_period,
    axial_period,
    run,
)

VALUES = ("theta_max", "theta_osc", "amplification", "growth", "mu_snap", "t_snap")
STARTS = {
    "sudden": dict(rate=0.1, window="snap"),
    # a pulse on the held arch, then a sudden start at 0.5 per t*
    "pulsed": dict(rate=0.5, force=2.0, force_duration=0.5, t_hold=0.8, window="snap"),
    "ramped": dict(rate=0.1, t_ramp=1.0, window="snap"),
}


def _quiet_run(*args, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RodWarning)
        return run(*args, **kwargs)


def _check_bounds(r, ref):
    e = r.errors
    checked = []
    for k in VALUES:
        v, w = getattr(r, k), getattr(ref, k)
        if v is None:
            assert w is None and e["total"][k] is None
            continue
        if e["total_is_lower_bound"][k]:  # a part is unknown, and says why
            assert any(u in e["unknown"] for u in ("time", "mesh", f"time:{k}"))
            continue
        assert abs(v - w) <= e["total"][k], (k, v, w, e["total"][k])
        checked.append(k)
    return checked


@pytest.mark.parametrize("start", sorted(STARTS))
def test_total_error_bounds_a_run_refined_in_nodes_and_step(start):
    arch = ArchSpec(n_nodes=VALIDATED_MIN_NODES, dalpha=0.01)
    r = run(arch, Protocol(**STARTS[start]), accuracy=0.01, mesh_error=True)
    e = r.errors
    assert e["met"] is True and not r.warnings
    # reference: twice the nodes (mesh error ~4x smaller), a quarter of the step (~16x)
    ref = _quiet_run(
        dataclasses.replace(arch, n_nodes=2 * arch.n_nodes - 1),
        dataclasses.replace(r.protocol, dt=e["dt"] / 4),
    )
    checked = _check_bounds(r, ref)
    assert {"theta_max", "theta_osc", "growth"} <= set(checked)
    if start == "ramped":  # no axial waves excited: the snap's time error is estimated
        assert {"mu_snap", "t_snap"} <= set(checked)
    else:  # Δt = 0.0025 t* does not resolve them: stated unknown, total a lower bound
        assert e["axial_waves_resolved"] is False
        assert "axial waves" in e["unknown"]["time:mu_snap"]
        assert e["time"]["mu_snap"] is None and e["total_is_lower_bound"]["mu_snap"]


def test_snap_time_error_is_estimated_once_the_axial_waves_are_resolved():
    # starting from dt = period/4, one halving resolves the axial waves (dt <= period/8)
    arch = ArchSpec(n_nodes=VALIDATED_MIN_NODES, dalpha=0.01)
    dt0 = axial_period(arch, Protocol().t_star) / 4
    r = run(arch, Protocol(**STARTS["pulsed"], dt=dt0), accuracy=0.01, mesh_error=True)
    e = r.errors
    assert e["axial_waves_resolved"] is True and not e["unknown"]
    ref = _quiet_run(
        dataclasses.replace(arch, n_nodes=2 * arch.n_nodes - 1),
        dataclasses.replace(r.protocol, dt=e["dt"] / 4),
    )
    assert set(_check_bounds(r, ref)) == {k for k in VALUES if getattr(r, k) is not None}


def test_step_doubling_cannot_see_the_snap_plateau_of_unresolved_axial_waves():
    # why μ_snap's time error is unknown at unresolved steps: after a sudden start at 0.5 per
    # t*, μ_snap at Δt = 0.005 and 0.0025 t* can agree far better than either agrees with a
    # resolved run (a plateau, not second-order convergence; 61 nodes: 10 times better)
    arch, base = ArchSpec(n_nodes=61, dalpha=0.01), Protocol(**STARTS["pulsed"])
    mu = [_quiet_run(arch, dataclasses.replace(base, dt=dt)).mu_snap for dt in (5e-3, 2.5e-3)]
    fine = _quiet_run(arch, dataclasses.replace(base, dt=axial_period(arch, base.t_star) / 32))
    assert abs(mu[1] - fine.mu_snap) > 3 * abs(mu[0] - mu[1])


def test_total_is_a_marked_lower_bound_when_a_part_is_not_asked_for():
    arch, proto = ArchSpec(n_nodes=VALIDATED_MIN_NODES, dalpha=0.01), Protocol(**STARTS["ramped"])
    only_time = run(arch, proto, accuracy=0.05)
    e = only_time.errors
    assert e["mesh"] is None and "mesh_error=True" in e["unknown"]["mesh"]
    assert all(e["total_is_lower_bound"][k] for k in ("theta_max", "mu_snap", "t_snap"))
    assert e["total"]["theta_max"] == e["time"]["theta_max"]
    assert "lower bound: mesh error not estimated" in repr(only_time)
    only_mesh = run(arch, proto, mesh_error=True)
    assert only_mesh.errors["time"] is None and "accuracy=" in only_mesh.errors["unknown"]["time"]
    assert only_mesh.errors["total_is_lower_bound"]["theta_max"]
    both = run(arch, proto, accuracy=0.05, mesh_error=True)
    eb = both.errors
    assert not eb["unknown"] and not any(eb["total_is_lower_bound"].values())
    assert eb["total"]["theta_max"] == pytest.approx(
        eb["time"]["theta_max"] + eb["mesh"]["theta_max"], rel=1e-15
    )


def test_mesh_below_the_validated_minimum_warns_and_is_not_met():
    with pytest.warns(RodWarning, match="validated minimum of 81 nodes"):
        r = run(ArchSpec(n_nodes=11, dalpha=0.01), Protocol(**STARTS["ramped"]), accuracy=0.05)
    assert r.errors["met"] is False and r.errors["time"]["theta_max"] <= 0.05 * r.theta_max
    assert "validated minimum" in r.warnings[0] and r.summary()["warnings"] == list(r.warnings)
    assert "warning: n_nodes = 11" in repr(r)
    with warnings.catch_warnings():
        warnings.simplefilter("error", RodWarning)
        ok = run(ArchSpec(n_nodes=VALIDATED_MIN_NODES), Protocol(rate=0.5))
    assert ok.warnings == ()


def test_snap_past_the_flat_state_warns():
    arch = ArchSpec(n_nodes=VALIDATED_MIN_NODES)
    with pytest.warns(RodWarning, match="mu = .* < 0"):
        fast = run(arch, Protocol(rate=10.0))
    assert fast.mu_snap < 0 and any("lower the rate" in w for w in fast.warnings)
    # already at 1 per t* the perfect arch snaps at mu = -0.02; at 0.5 per t* it snaps under
    # compression, without a warning (checked in the test above)
    assert run(arch, Protocol(rate=0.5)).mu_snap > 0


@pytest.mark.parametrize("dt", [1e-320, 0.0, -1e-3, DT_MIN / 2, 1.5, float("nan")])
def test_time_step_outside_its_range_is_a_parameter_error(dt):
    with pytest.raises(ParameterError, match=r"dt \(t\* units\) must be .*\[1e-06, 1\]"):
        run(ArchSpec(n_nodes=21), Protocol(dt=dt))


def test_rod_quantities_converge_smoothly_in_the_nodes():
    # the `vmtruss rod` case with a pulse (snap window): 61, 81, 101 and 121 nodes agree within
    # their mesh estimates, and the θ_osc window is the same physical length on every mesh
    proto = Protocol(force=2.0, window="snap", dt=0.0025)
    rs = [_quiet_run(ArchSpec(n_nodes=n), proto, mesh_error=True) for n in (61, 81, 101, 121)]
    for k in (*VALUES, "antisymmetric_period"):
        if getattr(rs[0], k) is None:
            continue
        for a, b in itertools.combinations(rs, 2):
            diff = abs(getattr(a, k) - getattr(b, k))
            assert diff <= a.errors["mesh"][k] + b.errors["mesh"][k], (k, a.arch.n_nodes)
    lengths = [r.osc_window[1] - r.osc_window[0] for r in rs]
    assert max(lengths) < 1.02 * min(lengths)


def test_cli_reports_the_antisymmetric_period_and_the_warnings():
    cli = "import sys; from truss.cli import main; sys.exit(main())"
    p = subprocess.run(
        [sys.executable, "-c", cli, "rod", "--nodes", "21", "--force", "2", "--json"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    assert out["antisymmetric_period"] == pytest.approx(
        antisymmetric_period(ArchSpec(n_nodes=21), 0.35), rel=1e-12
    )
    assert out["time_unit"] == "t_star" and out["warnings"]
    assert p.stderr.count("warning: n_nodes = 21") == 1 and "Traceback" not in p.stderr
