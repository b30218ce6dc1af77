"""``vmtruss derive``: table, JSON, LaTeX and one-line errors."""

import json
import subprocess
import sys

import pytest

from truss.cli import main


def test_json_keys_and_values(capsys):
    assert main(["derive", "--json"]) == 0
    obj = json.loads(capsys.readouterr().out)
    keys = ["a0", "a1", "a2", "a3", "a4", "b1", "b2", "b3", "b4"]
    assert all(isinstance(obj[k], float) for k in keys)
    assert set(obj["symbolic"]) >= set(keys)
    # closed forms at the defaults beta = 0.110, L0C = 0.655 (the paper's formulas)
    b, lc = 0.110, 0.655
    assert obj["a0"] == pytest.approx(b / 3, rel=1e-15)
    assert obj["a3"] == pytest.approx(2 * (2 + lc) / 3, rel=1e-15)
    assert obj["b1"] == pytest.approx((2 + lc * (2 + lc)) * b / (3 * lc**2), rel=1e-15)
    assert obj["b4"] == pytest.approx((2 + lc) ** 2 / (24 * lc**2), rel=1e-15)


def test_json_other_parameters(capsys):
    assert main(["derive", "--json", "--beta", "0.2", "--l0c", "1.5"]) == 0
    obj = json.loads(capsys.readouterr().out)
    assert obj["b2"] == pytest.approx((2 + 1.5) ** 2 / (6 * 1.5), rel=1e-15)
    assert obj["a1"] == pytest.approx(2 * 0.2 / 3, rel=1e-15)


def test_table(capsys):
    assert main(["derive"]) == 0
    out = capsys.readouterr().out
    for name in ("a0", "b4", "U0"):
        assert f"\n{name} " in out
    assert "beta/3" in out


def test_latex(capsys):
    assert main(["derive", "--latex"]) == 0
    out = capsys.readouterr().out
    assert r"\ddot{\psi}_A" in out and r"\delta\hat{\alpha}" in out


@pytest.mark.parametrize("value", ["-1", "0", "nan", "text", "inf"])
@pytest.mark.parametrize("option", ["--beta", "--l0c"])
def test_bad_values_one_line(option, value):
    proc = subprocess.run(
        [
            sys.executable,
            "-c",
            "import sys; from truss.cli import main; sys.exit(main())",
            "derive",
            option,
            value,
        ],
        capture_output=True,
        text=True,
    )
    assert proc.returncode != 0
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert option in lines[0] and "> 0" in lines[0]
    assert "Traceback" not in proc.stderr
