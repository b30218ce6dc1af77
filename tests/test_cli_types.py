"""Numbers are typed: a string where a number belongs is refused, naming the key, in the API's
Experiment, in experiment files and in scene files (the command line exits with status 2 and
one line on stderr, and writes nothing)."""

from __future__ import annotations

import pytest

from truss import Experiment, ParameterError
from truss.cli import main
from truss.validation import NumberText, as_finite, as_int_in_range


def _status(argv) -> int:
    try:
        return main(argv)
    except SystemExit as exc:  # argparse refuses a value from inside the parser
        return exc.code


def _fail(*args, **kwargs):
    raise AssertionError("the computation started although an option was invalid")


# --------------------------------------------------------------------------- types (21.4)
def test_a_string_is_not_a_number_in_the_api():
    with pytest.raises(ParameterError) as info:
        Experiment(rate=0.1, mu0="0.35")
    assert str(info.value) == 'mu0: expected a number, got the string "0.35"'
    with pytest.raises(ParameterError, match=r"^rate .*expected a number, got the string"):
        Experiment(rate="0.1")
    with pytest.raises(ParameterError, match="n: expected a number"):
        as_int_in_range("n", "3", 1, 5)
    # text meant as a number (the command line, grid specifications) is read as one
    assert as_finite("x", NumberText("0.25")) == 0.25
    assert as_int_in_range("n", NumberText(" 3 "), 1, 5) == 3
    with pytest.raises(ParameterError, match=r"^x must be a finite number \(got 'abc'\)$"):
        as_finite("x", NumberText("abc"))


@pytest.mark.parametrize(
    "name, text, key",
    [
        ("e.json", '{"rate": 0.1, "mu0": "0.35"}', 'mu0: expected a number, got the string "0.35"'),
        ("e.json", '{"rate": "0.1"}', 'expected a number, got the string "0.1"'),
        ("e.toml", 'rate = 0.1\nrtol = "1e-9"\n', 'rtol: expected a number, got the string "1e-9"'),
        ("e.json", '{"rate": 0.1, "t_osc": "9.477"}', "t_osc"),
    ],
)
def test_experiment_files_refuse_strings(tmp_path, monkeypatch, capsys, name, text, key):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr("truss.cli._simulate.simulate", _fail)
    (tmp_path / name).write_text(text)
    assert _status(["simulate", "--experiment", name, "--json"]) == 2
    out = capsys.readouterr()
    assert out.out == "" and out.err.count("\n") == 1 and key in out.err
    assert "Traceback" not in out.err


@pytest.mark.parametrize(
    "scene, key",
    [
        ('[scene]\naccuracy = "1e-3"\n', "scene.accuracy"),
        ('[accuracy]\ncritical_rate = "1e-3"\n', "accuracy.critical_rate"),
        ('[model]\nbeta = "0.11"\n', "model.beta"),
        ('[model]\nalpha = "0.1"\n', "model.alpha"),
        ('[dynamics]\nrtol = "1e-9"\n', "dynamics.rtol"),
        ('[dynamics]\ngamma = [0.0, "1"]\n', "dynamics.gamma[1]"),
        ('[asymptotics]\ndigits = "16"\n', "asymptotics.digits"),
        ('[rod]\nenabled = false\nn_nodes = "21"\n', "rod.n_nodes"),
    ],
)
def test_scene_files_refuse_strings(tmp_path, monkeypatch, capsys, scene, key):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr("truss.job.run_section", _fail)
    (tmp_path / "s.toml").write_text(scene)
    assert _status(["run", "s.toml", "--out", "res"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert key in err and "expected a number, got the string" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.toml"]
