"""The dynamics section of the main job: scene validation, the study and the written files."""

import csv
import pathlib
import re

import numpy as np
import pytest

import asymptotics
import truss
from truss import ParameterError
from truss.dynamics import critical_rate
from truss.report.dynamics import write_report_section
from truss.sections import SECTIONS, Context, DynamicsStudy

MODEL = {"beta": 0.110, "l0c": 0.655, "t_osc": 9.477}
validate_scene_section = SECTIONS["dynamics"].validate


def study(config, model):
    return SECTIONS["dynamics"].study(config, Context.of(model))


def test_validate_fills_defaults_and_names_bad_keys():
    cfg = validate_scene_section({}, "dynamics")
    assert cfg["protocol"] == "adiabatic" and cfg["n_rates"] >= 2
    with pytest.raises(ParameterError, match=r"dynamics\.colour"):
        validate_scene_section({"colour": 1}, "dynamics")
    with pytest.raises(ParameterError, match=r"dynamics\.rate_max"):
        validate_scene_section({"rate_min": 0.5, "rate_max": 0.1}, "dynamics")
    with pytest.raises(ParameterError, match=r"dynamics\.dalpha\[1\]"):
        validate_scene_section({"dalpha": [1e-3, -1.0]}, "dynamics")
    with pytest.raises(ParameterError, match=r"dynamics\.protocol"):
        validate_scene_section({"protocol": "sudden"}, "dynamics")
    with pytest.raises(ParameterError, match=r"dynamics\.n_rates"):
        validate_scene_section({"n_rates": 2.5}, "dynamics")


@pytest.fixture(scope="module")
def small_study():
    cfg = validate_scene_section(
        {
            "n_rates": 3,
            "gamma": [0.0, 1.0],
            "nphase": 2,
            "method": "reference",
            "rtol": 1e-8,
            "critical_mu0": [0.35, 0.5],
        },
        "dynamics",
    )
    return study(cfg, MODEL)


def test_study_returns_data(small_study):
    s = small_study
    assert isinstance(s, DynamicsStudy) and s.curves_method == "reference"
    assert list(s.critical) == ["rest", "slow-manifold", "adiabatic", "ramp"]
    assert [scan.protocol for scan in s.scans] == list(s.critical)
    assert [(c.dalpha, c.gamma) for c in s.curves] == [(1e-3, 0.0), (1e-3, 1.0)]
    for c in s.curves:
        assert c.envelope.shape == c.best_phase.shape == s.rates.shape == (3,)
        assert c.phases.size == (2 if c.psi_a0 > 0 else 1)
    # the scan at the section's μ0 is the critical rate there (looser tolerances)
    scan = s.scans[1]
    assert scan.rate[0] == pytest.approx(s.critical["slow-manifold"].rate, rel=1e-7)


def test_write_report_section(small_study, tmp_path):
    out = write_report_section(small_study, tmp_path)
    assert out["curves_method"] == "reference"
    for f in out["files"]:
        assert (tmp_path / f).is_file() and f.startswith("dynamics_")
    rows = list(csv.DictReader(open(tmp_path / "dynamics_amplification.csv")))
    assert len(rows) == 3 * 2
    for r in rows:
        # growth and amplification are max|ψ_A| over δα̂ and over ψ_A⁰
        assert float(r["growth"]) == pytest.approx(
            float(r["max_abs_psi_a_envelope"]) / float(r["dalpha"]), rel=1e-12
        )
    crit = list(csv.DictReader(open(tmp_path / "dynamics_critical_rate.csv")))
    assert [r["protocol"] for r in crit] == ["rest", "slow-manifold", "adiabatic", "ramp"]
    # the section's critical rate is the API's (same defaults, tolerances 1e-11 vs 1e-12)
    ref = critical_rate(protocol="slow-manifold", mu0=0.35, rtol=1e-10, atol=1e-12)
    assert float(crit[1]["rate_c_per_t_osc"]) == pytest.approx(ref.rate, rel=1e-7)
    scan = list(csv.DictReader(open(tmp_path / "dynamics_critical_rate_vs_mu0.csv")))
    assert len(scan) == 4 * 2 and all(np.isfinite(float(r["rate_c_per_t_osc"])) for r in scan)


def test_matplotlib_only_in_the_report_layer():
    pattern = re.compile(r"^\s*(import|from)\s+matplotlib\b", re.M)
    roots = [pathlib.Path(truss.__file__).parent, pathlib.Path(asymptotics.__file__).parent]
    report = roots[0] / "report"
    offenders = [
        str(p)
        for root in roots
        for p in root.rglob("*.py")
        if report not in p.parents and pattern.search(p.read_text(encoding="utf-8"))
    ]
    assert offenders == []
