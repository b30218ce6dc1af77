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
    mu0 = shipped["grid"]["mu0"]
    for r in shipped["rows"]:
        assert r["rel_diff"] == pytest.approx((r["truss"] - r["rod"]) / abs(r["rod"]), rel=1e-12)
        # only dynamic maxima are graded; μ_snap on max(|μ_snap,rod|, 0.1), absolute near 0
        if r["kind"] == "pre-snapped":
            assert r["grade"] == "pre-snapped" and r["reason"]
            assert mu0 in (r["rod"], r["truss"]) or r["quantity"] != "mu_snap"
        elif r["kind"] == "static":
            assert r["grade"] == "static" and r["quantity"] != "mu_snap"
            assert "static" in (r["kind_rod"], r["kind_truss"])
        else:
            scale = max(abs(r["rod"]), 0.1) if r["quantity"] == "mu_snap" else abs(r["rod"])
            assert r["grade"] == grade((r["truss"] - r["rod"]) / scale) and not r["reason"]
        # the truss's maximum is static exactly when it lies at t = 0
        assert (r["kind_truss"] == "static") == (r["t_max_truss"] <= 1e-6)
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
    for g in shipped["grades"]:  # every row is counted once, graded or set apart
        n = sum(
            1 for r in shipped["rows"] if (r["model"], r["quantity"]) == (g["model"], g["quantity"])
        )
        assert g["10%"] + g["30%"] + g["fail"] + g["not graded"] == n


def test_pre_snapped_scenarios_are_set_apart(shipped):
    # a precursor large enough to snap the rod before the unloading (μ_snap = μ0): not a
    # "fail" of the truss but a scenario outside the comparison
    mu0 = shipped["grid"]["mu0"]
    pre = [r for r in shipped["rows"] if r["quantity"] == "mu_snap" and r["rod"] == mu0]
    assert pre and all(r["kind"] == "pre-snapped" and "snapped" in r["reason"] for r in pre)
    assert not any(r["grade"] == "fail" for r in shipped["rows"] if r["kind"] == "pre-snapped")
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
