"""Truss-versus-rod check, the scene section and the CLI of the rod."""

import json
import subprocess
import sys

import numpy as np
import pytest

from truss import ParameterError, phase_envelope, simulate
from truss.rod import (
    ArchSpec,
    arch_equilibrium,
    compare_with_truss,
    shallow_bifurcation,
    shallow_fold,
)
from truss.sections import SECTIONS

validate_scene_section = SECTIONS["rod"].validate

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


def _leaves(x, path=""):
    if isinstance(x, dict):
        for k, v in x.items():
            yield from _leaves(v, f"{path}.{k}")
    elif isinstance(x, list):
        for i, v in enumerate(x):
            yield from _leaves(v, f"{path}[{i}]")
    else:
        yield path, x


@pytest.fixture(scope="module")
def small_check():
    return compare_with_truss(
        rates=(0.5,),
        forces=(2.0,),
        n_phase=1,
        dalpha_growth=(0.1,),
        n_nodes=41,
        validity_rates=(0.5,),
        validity_gammas=(0.0, 1.0),
        validity_models=("linear", "quartic"),
        validity_phases=1,
    )


def test_check_has_a_finite_value_everywhere(small_check):
    # compare_with_truss() turns non-finite numbers into None (JSON null): none may be left here
    bad = [p for p, v in _leaves(small_check) if v is None or (isinstance(v, float) and not v == v)]
    assert bad == []
    json.dumps(small_check, allow_nan=False)
    assert small_check["truss_available"] is True


def test_check_statics_against_closed_forms(small_check):
    st = small_check["statics"]
    b, lc = 0.110, 0.655
    # truss: the closed forms in β, L0C (by hand from the printed coefficients)
    mu_c = lc**2 * (lc + 2) / 16 + 2 * b * (lc**2 + 2 * lc + 2) / (lc * (lc + 2) ** 2)
    mu_star = (4 * b + 3 * 2 ** (1 / 3) * b ** (2 / 3)) / (2 * (lc + 2))
    assert st["truss"]["mu_c"] == pytest.approx(mu_c, rel=1e-12)
    assert st["truss"]["mu_star"] == pytest.approx(mu_star, rel=1e-12)
    # rod: the shallow inextensible arch (μ_c = 1/4 where tan(τ/2) = τ/2, μ* = min μ(τ)),
    # up to the mesh (41 nodes) and finite-α (α = 0.1) errors of a few 1e-3; the gap
    # μ_c − μ* (3e-3) is a difference of two nearby thresholds and agrees to 10 %
    shallow_c, shallow_star = shallow_bifurcation()[1], shallow_fold()[1]
    assert st["shallow_closed_form"] == {"mu_c": shallow_c, "mu_star": shallow_star}
    assert shallow_c == pytest.approx(0.25, abs=1e-14)
    assert st["rod"]["mu_c"] == pytest.approx(shallow_c, abs=0.01)
    assert st["rod"]["mu_star"] == pytest.approx(shallow_star, abs=0.01)
    gap = st["rod"]["mu_c"] - st["rod"]["mu_star"]
    assert gap == pytest.approx(shallow_c - shallow_star, rel=0.1)


def test_check_mapping_and_truss_runs(small_check):
    out = small_check
    m = out["mapping"]["at_mu0"]
    # the rod's static response to the imperfection, recomputed from the rod
    a = ArchSpec(n_nodes=41, dalpha=1e-3)
    th = arch_equilibrium(a, 0.35)["theta"] / a.delta_alpha
    assert m["rod_theta_per_dalpha"] == pytest.approx(th, rel=1e-12)
    # the truss's (linear model): ψ_A = a0 δα̂/(2f) at the inverted state, with the printed
    # coefficients and ψ_S the most negative root of the equilibrium cubic
    b, lc, mu = 0.110, 0.655, 0.35
    psi_s = min(np.roots([2 / 3, 0.0, 4 * b / 3 - 2 * (lc + 2) / 3 * mu, -2 * b / 3]).real)
    f = b * (lc**2 + 2 * lc + 2) / (3 * lc**2) - (lc + 2) ** 2 / (6 * lc) * mu
    f += (lc + 2) / (6 * lc) * psi_s**2
    assert m["truss_psi_a_per_dalpha"] == pytest.approx(b / 3 / (2 * f), rel=1e-10)
    # the truss runs: the linear model is linear in ψ_A⁰ and δα̂, so the amplification and the
    # growth equal those of independent runs at other amplitudes
    # (the rod's "snap" window is the truss's "first-stroke": the same snap stroke)
    assert out["settings"]["window_truss"] == "first-stroke"
    kw = dict(mu0=0.35, protocol="rest", window="first-stroke")
    row = out["amplification_vs_rate"][0]
    env = phase_envelope(0.5, nphase=8, refine=False, psi_a0=1e-3, **kw)
    assert row["truss_amplification"] == pytest.approx(env.amplification, rel=1e-7)
    grow = out["growth_vs_rate"]["0.1"][0]
    ref = simulate(0.5, dalpha=1e-3, **kw)
    assert grow["truss_growth"] == pytest.approx(ref.growth, rel=1e-7)
    # a snap under dynamic unloading comes after the static loss of the inverted state
    for r in (row, grow):
        assert r["rod_mu_snap"] < out["statics"]["rod"]["mu_star"]
        assert r["truss_mu_snap"] < out["statics"]["truss"]["mu_star"]
        assert r["truss_mu_snap"] == pytest.approx(ref.mu_snap, rel=1e-7)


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
        timeout=600,
    )
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    # the command runs the experiment its options describe (the same deterministic run here)
    from truss.rod import Protocol, run

    res = run(
        ArchSpec(n_nodes=31, dalpha=0.1), Protocol(rate=0.5, force=1.0, window="through-snap")
    )
    want = json.loads(json.dumps(res.summary()))
    for key in ("theta_max", "theta_osc", "amplification", "growth", "mu_snap"):
        assert out[key] == pytest.approx(want[key], rel=1e-12), key
    # the growth is per δα = α δα̂ = 0.01 rad; the pulse excites a precursor (θ_osc > 0)
    assert out["growth"] == pytest.approx(out["theta_max"] / 0.01, rel=1e-12)
    assert out["theta_osc"] > 0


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


def _check_grade(r):
    """The grading rules, from the row's own values: only dynamic maxima are graded, μ_snap on
    the scale max(|μ_snap,rod|, 0.1) (absolute near μ_snap = 0)."""
    if r["kind"] == "pre-snapped":
        assert r["grade"] == "pre-snapped" and "mu0" in r["reason"]
        return
    static = r["quantity"] != "mu_snap" and "static" in (r["kind_rod"], r["kind_truss"])
    assert r["kind"] == ("static" if static else "dynamic")
    if static:
        assert r["grade"] == "static" and "start of its window" in r["reason"]
        return
    scale = max(abs(r["rod"]), 0.1) if r["quantity"] == "mu_snap" else abs(r["rod"])
    d = abs(r["truss"] - r["rod"]) / scale
    assert r["grade"] == ("10%" if d <= 0.1 else "30%" if d <= 0.3 else "fail")
    assert r["reason"] == ""


def test_check_has_the_calibration_and_the_validity_rows(small_check):
    cal = small_check["calibration"]
    for key in ("beta", "l0c", "time_unit_mode", "t_unit"):
        assert key in cal
    assert cal["time_unit_mode"] == "antisymmetric"
    assert cal["nodes"] == [41, 81]
    # the calibrated truss reproduces the rod's extrapolated thresholds (closed forms)
    assert cal["truss_mu_c"] == pytest.approx(cal["mu_c"]["value"], abs=1e-10)
    assert cal["truss_mu_star"] == pytest.approx(cal["mu_star"]["value"], abs=1e-10)
    rows = small_check["validity"]
    assert {r["model"] for r in rows} == {"linear", "quartic"}
    assert {r["quantity"] for r in rows} == {"theta_max", "amplification", "growth", "mu_snap"}
    for r in rows:
        for key in ("rate", "dalpha", "gamma", "model", "quantity", "rod", "truss", "rel_diff"):
            assert key in r
        for key in ("kind", "kind_rod", "kind_truss", "t_max_rod", "t_max_truss", "reason"):
            assert key in r
        assert r["rel_diff"] == pytest.approx((r["truss"] - r["rod"]) / abs(r["rod"]), rel=1e-12)
        _check_grade(r)
        assert r["rod_error"] is not None and r["rod_error"] >= 0
        # 𝒜 = G/γ in both models (θ_osc = γ δα)
    amp = [r for r in rows if r["quantity"] == "amplification"]
    assert amp and all(r["gamma"] == 1.0 for r in amp)
    # the other time unit is shown next to the chosen one
    assert set(small_check["time_unit_effect"]) == {"antisymmetric", "symmetric"}


def test_cli_check_rod_json_validity_rows_say_where_the_maxima_are():
    p = subprocess.run(
        [sys.executable, "-c", CLI, "check-rod", "--json", "--nodes", "41", "--rates", "0.5"]
        + ["--n-phase", "1", "--validity-rates", "0.1,0.5"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    rows = out["validity"]
    assert rows and {r["kind"] for r in rows} <= {"static", "dynamic", "pre-snapped"}
    for r in rows:
        assert isinstance(r["t_max_rod"], float) and isinstance(r["t_max_truss"], float)
        _check_grade(r)
    # a rod mesh below the validated minimum is said once, not once per rod run
    assert p.stderr.count("below the validated minimum") == 1
    assert any("validated minimum" in w for w in out["rod_warnings"])
