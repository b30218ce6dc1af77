"""The dynamics section of the main job: scene validation and the written files."""

import csv

import pytest

from truss import ParameterError
from truss.dynamics import critical_rate, validate_scene_section, write_report_section


def test_validate_fills_defaults_and_names_bad_keys():
    cfg = validate_scene_section({}, "dynamics")
    assert cfg["protocol"] == "slow-manifold" and cfg["n_rates"] >= 2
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


def test_write_report_section(tmp_path):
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
    cfg["model"] = {"beta": 0.110, "l0c": 0.655, "t_osc": 9.477}
    out = write_report_section(cfg, tmp_path)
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
    assert [r["protocol"] for r in crit] == ["rest", "slow-manifold", "ramp"]
    # the section's critical rate is the API's (same defaults, tolerances 1e-11 vs 1e-12)
    ref = critical_rate(protocol="slow-manifold", mu0=0.35, rtol=1e-10, atol=1e-12)
    assert float(crit[1]["rate_c_per_t_osc"]) == pytest.approx(ref.rate, rel=1e-7)
