"""Scene files and the main job (``vmtruss run``): validation, atomic output, CLI errors."""

import json
import os
import subprocess
import sys

import pytest

from truss import ParameterError
from truss.job import run_scene
from truss.scenes import load_scene, shipped_scenes

# A small scene: the dynamics section only, on a coarse rate grid (runs in a few seconds).
SMALL = """
[scene]
name = "small"
description = "test"

[model]
beta = 0.110
l0c = 0.655

[dynamics]
n_rates = 3
nphase = 2
gamma = [0.0]
critical_mu0 = [0.35]

[asymptotics]
enabled = false

[rod]
enabled = false
"""


def _cli(*args, cwd=None):
    code = "import sys; from truss.cli import main; sys.exit(main())"
    env = dict(os.environ)
    if env.get("PYTHONPATH"):  # a source-tree run: keep it valid in another cwd
        env["PYTHONPATH"] = os.pathsep.join(
            map(os.path.abspath, env["PYTHONPATH"].split(os.pathsep))
        )
    return subprocess.run(
        [sys.executable, "-c", code, *args], capture_output=True, text=True, cwd=cwd, env=env
    )


def test_default_scene_is_shipped_and_valid():
    assert "default" in shipped_scenes()
    scene = load_scene("default")
    assert scene.name == "default"
    assert list(scene.sections) == ["statics", "dynamics", "asymptotics", "rod"]
    assert scene.model == {"beta": 0.110, "l0c": 0.655, "t_osc": 9.477, "alpha": None}
    assert scene.accuracy.default is None  # the default scene states no accuracy target


@pytest.mark.parametrize(
    "text, names",
    [
        ("[model]\nbeta = -1\n", "model.beta"),
        ("[model]\nbeta = 'x'\n", "model.beta"),
        ("[model]\ngamma = 1\n", "model.gamma"),
        ("[bogus]\n", "bogus"),
        ("[dynamics]\nmu0 = 0.1\n", "dynamics.mu0"),
        ("[dynamics]\nenabled = 3\n", "dynamics.enabled"),
        ("[scene]\nname = 'a b'\n", "scene.name"),
        ("[model\n", "not valid TOML"),
    ],
)
def test_bad_scene_names_the_key(tmp_path, text, names):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(ParameterError, match=names.replace(".", r"\.")):
        load_scene(path)


def test_missing_scene_lists_the_shipped_ones():
    with pytest.raises(ParameterError, match="'default'"):
        load_scene("no-such-scene")


def test_run_writes_a_complete_folder(tmp_path):
    path = tmp_path / "small.toml"
    path.write_text(SMALL)
    out = tmp_path / "res"
    summary = run_scene(load_scene(path), out)
    files = {p.name for p in out.iterdir()}
    assert {"report.md", "summary.json"} <= files
    assert json.loads((out / "summary.json").read_text()) == json.loads(json.dumps(summary))
    listed = set(summary["sections"]["dynamics"].get("files", []))
    assert listed <= files
    # Nothing but the folder itself is left beside it (no partial directories).
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".")] == []
    # The numbers are the physics: closed forms in β, L0C (by hand from the printed
    # coefficients), the paper's t_osc and c, and c = a0 t_osc/√κ with a0 = β/3 per protocol.
    dyn = summary["sections"]["dynamics"]
    b, lc = 0.110, 0.655
    mu_c = lc**2 * (lc + 2) / 16 + 2 * b * (lc**2 + 2 * lc + 2) / (lc * (lc + 2) ** 2)
    assert dyn["mu_c"] == pytest.approx(mu_c, rel=1e-12)
    assert dyn["mu_star"] == pytest.approx(
        (4 * b + 3 * 2 ** (1 / 3) * b ** (2 / 3)) / (2 * (lc + 2)), rel=1e-12
    )
    assert dyn["t_osc_computed"] == pytest.approx(9.477, rel=3e-4)
    assert dyn["c"]["slow-manifold"] == pytest.approx(0.385, rel=0.01)
    for protocol, c in dyn["c"].items():
        kappa = dyn["kappa_per_t_osc2"][protocol]
        assert c == pytest.approx(b / 3 * 9.477 / kappa**0.5, rel=1e-9), protocol

    # A second run replaces the folder that the first one wrote: a file left in it by hand is
    # gone, the same files are written, the same numbers and tables (only timings differ).
    (out / "stale.txt").write_text("from before")
    tables = {p.name: p.read_bytes() for p in out.glob("*.csv")}
    assert tables
    again = run_scene(load_scene(path), out)
    assert {p.name for p in out.iterdir()} == files
    assert json.loads((out / "summary.json").read_text()) == json.loads(json.dumps(again))
    assert _without_timings(again) == _without_timings(summary)
    assert {p.name: p.read_bytes() for p in out.glob("*.csv")} == tables
    assert sorted(p.name for p in tmp_path.iterdir()) == ["res", "small.toml"]


def _without_timings(summary):
    if isinstance(summary, dict):
        return {k: _without_timings(v) for k, v in summary.items() if k != "seconds"}
    if isinstance(summary, list):  # the engine's choices carry their own seconds
        return [_without_timings(v) for v in summary]
    return summary


def test_failed_run_leaves_nothing(tmp_path, monkeypatch):
    import truss.report.dynamics as dyn

    def boom(config, outdir):
        (outdir / "half.csv").write_text("partial")
        raise RuntimeError("section failed")

    monkeypatch.setattr(dyn, "write_report_section", boom)
    path = tmp_path / "small.toml"
    path.write_text(SMALL)
    with pytest.raises(RuntimeError, match="section failed"):
        run_scene(load_scene(path), tmp_path / "res")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["small.toml"]


def test_refuses_to_replace_a_foreign_folder(tmp_path):
    path = tmp_path / "small.toml"
    path.write_text(SMALL)
    foreign = tmp_path / "mine"
    foreign.mkdir()
    (foreign / "notes.txt").write_text("keep me")
    with pytest.raises(ParameterError, match="not written by vmtruss"):
        run_scene(load_scene(path), foreign)
    assert (foreign / "notes.txt").read_text() == "keep me"


def test_cli_bad_scene_is_one_line_and_writes_nothing(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text("[dynamics]\nrate_min = -2\n")
    res = _cli("run", str(path), "--out", str(tmp_path / "out"), cwd=tmp_path)
    assert res.returncode == 2
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and "dynamics.rate_min" in lines[0], res.stderr
    assert "Traceback" not in res.stderr
    assert not (tmp_path / "out").exists()


def test_cli_run_prints_the_folder(tmp_path):
    path = tmp_path / "small.toml"
    path.write_text(SMALL)
    res = _cli("run", str(path), "--quiet", cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    folder = res.stdout.strip().splitlines()[-1]
    assert folder.endswith("results/small")
    assert (tmp_path / "results" / "small" / "report.md").is_file()


def test_cli_without_command_shows_help():
    res = _cli()
    assert res.returncode == 2
    assert "COMMAND" in res.stderr
