"""The README's tour runs as written, so the front page cannot drift from the code."""

import pathlib
import re
import shlex

README = pathlib.Path(__file__).resolve().parents[1] / "README.md"


def _blocks(lang):
    assert README.is_file(), "the tests run from a checkout: README.md must be beside tests/"
    return re.findall(rf"```{lang}\n(.*?)```", README.read_text(encoding="utf-8"), re.S)


def test_python_tour_runs(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (code,) = _blocks("python")
    namespace: dict = {}
    exec(compile(code, "README.md", "exec"), namespace)  # noqa: S102 - our own README
    # The numbers the tour's comments quote are what the code computes (to their printed digits).
    cp = namespace["cp"]
    assert round(cp.mu_c, 5) == 0.24935 and round(cp.mu_star, 5) == 0.24628
    assert round(cp.t_osc, 4) == 9.4790


def test_cli_tour_names_real_commands_and_options():
    from truss.cli import build_parser

    parser = build_parser()
    commands = [line.split("#")[0].strip() for line in _blocks("bash")[1].strip().splitlines()]
    for cmd in filter(None, commands):
        args = shlex.split(cmd)[1:]
        # parse_known_args: every option must be known to its sub-command.
        ns, unknown = parser.parse_known_args(args)
        assert unknown == [], (cmd, unknown)
        assert ns.func is not None
