"""``vmtruss run`` reports each section on stderr as it starts and as it ends, in order (a tqdm
bar in between for a section that reports its progress); stdout holds only the results folder or
the JSON summary."""

from __future__ import annotations

import io
import json

import truss
from truss.cli import main
from truss.scenes import load_scene


# --------------------------------------------------------------------------- vmtruss run
def _stub_section(name, config, context, outdir):
    (outdir / f"{name}.txt").write_text(name)
    return {"files": [f"{name}.txt"], "choices": []}


def _stub_section_with_steps(name, config, context, outdir):
    if name == "statics":  # the one section of the stub that reports its steps
        for i in range(1, 4):
            context.step(i, 3)
    return _stub_section(name, config, context, outdir)


def test_run_reports_each_section_as_it_starts_and_ends(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr("truss.job.run_section", _stub_section)
    assert main(["run", "--out", "res"]) == 0
    out = capsys.readouterr()
    assert out.out.strip() == str((tmp_path / "res").resolve())  # stdout: the folder only
    sections = list(load_scene("default").sections)
    want = []
    for name in sections:
        want += [f"vmtruss run: section {name} ...", f"vmtruss run: section {name} ... done in"]
    lines = out.err.splitlines()
    assert len(lines) == len(want)
    for line, start in zip(lines, want, strict=True):
        assert line.startswith(start), (line, start)
    # --json: stdout holds the summary only; --quiet: no progress
    assert main(["run", "--out", "res", "--json"]) == 0
    out = capsys.readouterr()
    assert list(json.loads(out.out)["sections"]) == sections
    assert main(["run", "--out", "res", "--quiet"]) == 0
    assert capsys.readouterr().err == ""


def test_a_section_that_reports_progress_gets_a_bar(tmp_path, monkeypatch, capsys):
    from truss.cli._run import SectionProgress

    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr("truss.job.run_section", _stub_section_with_steps)
    events = []
    stream = io.StringIO()
    show = SectionProgress(stream)

    def record(name, event, value=None):
        events.append((name, event, value if event != "done" else "s"))
        show(name, event, value)

    truss.job.run_scene(load_scene("default"), tmp_path / "res", progress=record)
    first = [e for e in events if e[0] == "statics"]
    assert first == [("statics", "start", None)] + [
        ("statics", "step", (i, 3)) for i in (1, 2, 3)
    ] + [("statics", "done", "s")]
    others = [e for e in events if e[0] != "statics"]
    assert all(e[1] != "step" for e in others)  # sections without progress: no bar
    text = stream.getvalue()
    assert "section statics:" in text and "/3 [" in text  # the tqdm bar of the statics section
    starts = [n for n, e, _ in events if e == "start"]
    assert starts == list(load_scene("default").sections)
