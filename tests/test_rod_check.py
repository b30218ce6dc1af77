"""Truss-versus-rod check, the scene section and the CLI of the rod."""

import json
import subprocess
import sys

import pytest

from truss import ParameterError
from truss.rod import ArchSpec, check, equilibrium, validate_scene_section

CLI = "import sys; from truss.cli import main; sys.exit(main())"


def test_scene_section_validation():
    cfg = validate_scene_section({}, "rod")
    assert cfg["n_nodes"] == 61 and cfg["rates"] == [0.1, 0.25, 0.5, 1.0]
    with pytest.raises(ParameterError, match=r"rod\.bogus"):
        validate_scene_section({"bogus": 1}, "rod")
    with pytest.raises(ParameterError, match=r"rod\.n_nodes"):
        validate_scene_section({"n_nodes": 60}, "rod")
    with pytest.raises(ParameterError, match=r"rod\.alpha"):
        validate_scene_section({"alpha": 2.0}, "rod")
    with pytest.raises(ParameterError, match=r"rod\.rates\[1\]"):
        validate_scene_section({"rates": [0.1, -1.0]}, "rod")
    with pytest.raises(ParameterError, match=r"rod\.truss_model"):
        validate_scene_section({"truss_model": "cubic"}, "rod")


def test_check_small_is_consistent_and_json_clean():
    out = check(rates=(0.5,), forces=(2.0,), n_phase=1, dalpha_growth=(0.1,), n_nodes=31)
    json.dumps(out, allow_nan=False)  # no NaN/inf anywhere
    st = out["statics"]
    # both models lose the inverted state's stability near μ = 1/4 (31 nodes: mesh error ~ 1 %)
    assert st["rod"]["mu_c"] == pytest.approx(0.25, abs=0.01)
    assert st["rod"]["mu_star"] < st["rod"]["mu_c"]
    if out["truss_available"]:
        assert st["truss"]["mu_c"] == pytest.approx(0.25, abs=0.01)
        m = out["mapping"]["at_mu0"]
        # the mapping is the ratio of the two static responses, recomputed here from the rod
        a = ArchSpec(n_nodes=31, dalpha=1e-3)
        th = equilibrium(a, 0.35)["theta"] / a.delta_alpha
        assert m["rod_theta_per_dalpha"] == pytest.approx(th, rel=1e-12)
        assert m["c"] == pytest.approx(th / m["truss_psi_a_per_dalpha"], rel=1e-12)
    row = out["amplification_vs_rate"][0]
    assert row["rod_amplification"] == pytest.approx(
        row["rod_theta_max"] / row["rod_theta_osc"], rel=1e-12
    )


def test_cli_rod_json_keys():
    p = subprocess.run(
        [
            sys.executable,
            "-c",
            CLI,
            "rod",
            "--nodes",
            "31",
            "--rate",
            "0.5",
            "--dalpha",
            "0.1",
            "--force",
            "1",
            "--json",
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    for key in ("theta_max", "theta_osc", "amplification", "growth", "mu_snap"):
        assert key in out
    assert out["growth"] == pytest.approx(out["theta_max"] / 0.01, rel=1e-12)  # δα = α δα̂ = 0.01


def test_windows_are_nested():
    from truss.rod import Protocol, run

    arch = ArchSpec(n_nodes=31, dalpha=0.01)
    res = {w: run(arch, Protocol(rate=0.25, window=w)) for w in ("to-snap", "snap", "through-snap")}
    assert res["to-snap"].window[1] == pytest.approx(res["to-snap"].t_snap)
    snap = res["snap"]
    assert snap.t_snap < snap.window[1] < snap.t_snap + snap.protocol.t_after
    # the end of the "snap" window is a local maximum of h
    i = int(abs(snap.t - snap.window[1]).argmin())
    assert snap.h[i] >= snap.h[i - 1] and snap.h[i] >= snap.h[i + 1]
    # larger windows cannot have smaller maxima
    assert res["to-snap"].theta_max <= snap.theta_max <= res["through-snap"].theta_max
