"""The shipped validity map: its schema, its internal consistency, its file handling and its
figure and tables in the report."""

import json

import pytest

from truss.report.rod import calibration_records, validity_figure
from truss.rod import VALIDITY_SCHEMA, grade, grade_table, load_validity, write_validity
from truss.rod import _validity_file as vf


@pytest.fixture(scope="module")
def shipped():
    return load_validity()


def test_shipped_map_schema_and_provenance(shipped):
    assert shipped["schema"] == VALIDITY_SCHEMA
    assert shipped["command"] == "python -m truss.rod validity"
    for key in ("date", "git_commit", "vmtruss_version", "numpy", "scipy", "elapsed_s"):
        assert key in shipped["provenance"]
    g = shipped["grid"]
    n = len(g["rates"]) * len(g["dalphas"]) * len(g["gammas"])
    n_amp = len(g["rates"]) * len(g["dalphas"]) * sum(1 for x in g["gammas"] if x > 0)
    # every scenario ran (or is listed as skipped with its reason)
    assert not shipped["skipped"]
    assert len(shipped["rows"]) == len(g["models"]) * (3 * n + n_amp)
    cal = shipped["calibration"]
    for key in ("beta", "l0c", "time_unit_mode", "t_unit"):
        assert key in cal


def test_shipped_rows_are_consistent(shipped):
    for r in shipped["rows"]:
        assert r["rel_diff"] == pytest.approx((r["truss"] - r["rod"]) / abs(r["rod"]), rel=1e-12)
        assert r["grade"] == grade(r["rel_diff"])
        assert r["rod_error"] >= 0 and r["truss_error"] >= 0
        if r["quantity"] == "growth":  # G = θ_max/δα, δα = α δα̂ (α = 0.1)
            th = next(
                x
                for x in shipped["rows"]
                if x["quantity"] == "theta_max"
                and all(x[k] == r[k] for k in ("rate", "dalpha", "gamma", "model"))
            )
            assert r["rod"] == pytest.approx(th["rod"] / (0.1 * r["dalpha"]), rel=1e-12)
            assert r["truss"] == pytest.approx(th["truss"] / (0.1 * r["dalpha"]), rel=1e-12)
    assert grade_table(shipped["rows"]) == shipped["grades"]
    assert grade(0.1) == "10%" and grade(-0.3) == "30%" and grade(0.31) == "fail"


def test_writing_is_atomic_and_reading_checks_the_schema(tmp_path, monkeypatch):
    path = tmp_path / "validity.json"
    path.write_text(json.dumps({"schema": VALIDITY_SCHEMA, "rows": []}))

    def interrupted(grid=None):
        raise KeyboardInterrupt

    monkeypatch.setattr(vf, "compute_validity", interrupted)
    with pytest.raises(KeyboardInterrupt):
        write_validity(path)
    assert json.loads(path.read_text())["rows"] == []  # the previous file is intact
    assert [p.name for p in tmp_path.iterdir()] == ["validity.json"]  # no temporary left
    bad = tmp_path / "other.json"
    bad.write_text(json.dumps({"schema": "something/else"}))
    with pytest.raises(ValueError, match="schema"):
        load_validity(bad)


def test_report_figure_and_calibration_table(shipped, tmp_path):
    name = validity_figure(shipped["rows"], tmp_path / "rod_validity.png")
    assert name == "rod_validity.png" and (tmp_path / name).stat().st_size > 10_000
    rows = calibration_records(shipped["calibration"])
    got = {r["quantity"]: r for r in rows}
    assert got["β"]["value"] == shipped["calibration"]["beta"]
    assert got["β"]["error"] == shipped["calibration"]["beta_error"]
    assert got["μ_c (rod)"]["error"] == shipped["calibration"]["mu_c"]["error"]
    assert all(r["meaning"] for r in rows)
