"""The rod's error-controlled mode: its estimates bound the actual errors; readable results."""

import dataclasses
import json
import subprocess
import sys

import pytest

from truss import ParameterError
from truss.rod import ArchSpec, Protocol, run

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
