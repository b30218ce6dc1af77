"""The readable report (``report.md``, ``report.html``) and the readable reprs of results."""

import html.parser
import json

import pytest

import truss
from truss import dynamics
from truss.job import run_section
from truss.report import markdown
from truss.scenes import MODEL_DEFAULTS
from truss.sections import SECTIONS, Context


class _Tags(html.parser.HTMLParser):
    def __init__(self):
        super().__init__()
        self.tags, self.images = [], []

    def handle_starttag(self, tag, attrs):
        self.tags.append(tag)
        if tag == "img":
            self.images.append(dict(attrs)["src"])


def _table_rows(lines, first_cell):
    return [ln for ln in lines if ln.startswith(f"| {first_cell} |")]


def test_section_has_units_meanings_and_the_paper(tmp_path):
    config = SECTIONS["statics"].validate({}, "statics")
    result = run_section("statics", config, Context.of(MODEL_DEFAULTS), tmp_path)
    lines = markdown.section_lines("statics", result, 0.25)
    assert lines[0] == "## Statics of the truss"
    # every value of the summary is in the table, with its unit and a meaning
    (row,) = _table_rows(lines, "t_osc")
    cells = [c.strip() for c in row.strip("|").split("|")]
    assert cells == ["t_osc", markdown.format_value(result["t_osc"]), "natural time", cells[3]]
    assert cells[3]
    # the paper's 1/4 against the computed μ_c, with the relative difference and a reason
    (mu_c,) = [ln for ln in _table_rows(lines, "μ_c") if "| 0.25 |" in ln]
    rel = (result["mu_c"] - 0.25) / 0.25
    assert f"{rel:+.2%} (agrees)" in mu_c and "shallow arch" in mu_c
    assert any(ln.startswith("- [statics.csv](statics.csv): ") for ln in lines)


def test_paper_rows_flag_what_is_not_reproduced():
    sections = {"dynamics": {"rate_c_per_t_osc": {"adiabatic": 0.105}, "c": {"adiabatic": 0.3855}}}
    rows = {r[0]: r for r in markdown.paper_rows(sections)}
    rate = rows["|μ̇|_c (per t_osc, adiabatic start)"]
    assert rate[1:3] == ["0.96", "0.105"] and "**differs**" in rate[3]
    assert "not reproduced" in rate[4]
    assert "(agrees)" in rows["c (adiabatic start)"][3]
    # a quantity computed by two sections is listed once
    both = {"statics": {"mu_c": 0.2494}, "dynamics": {"mu_c": 0.2494}}
    assert [r[0] for r in markdown.paper_rows(both)] == ["μ_c"]


_SUMMARY = {
    "scene": "small",
    "description": "a scene | with a bar",
    "sections": {
        "dynamics": {
            "seconds": 1.5,
            "mu_c": 0.2493515,
            "rate_c_per_t_osc": {"adiabatic": 0.1050965},
            "new_key_x": [1.0, 2.0],
            "files": ["dynamics_branches.png", "dynamics_statics.csv"],
        }
    },
    "choices": [
        {"section": "dynamics", "quantity": "critical_rate", "model": "linear", "method": "fast",
         "tolerance": 1e-9, "error_estimate": 3e-8, "seconds": 6.8, "reason": "scene setting"}
    ],
}  # fmt: skip


def test_markdown_tables_are_well_formed():
    lines = markdown.to_markdown(markdown.report_blocks(_SUMMARY))
    text = "\n".join(lines)
    assert "## The paper against this run" in text and "## How each number was obtained" in text
    assert "| new_key_x | [1, 2] |" in text  # an unknown key is listed as it is
    assert "![" in text and "(dynamics_branches.png)" in text
    # every row of a table has as many cells as its header (bars in cells are escaped)
    header = None
    for ln in lines:
        if not ln.startswith("|"):
            header = None
            continue
        n = ln.replace("\\|", "").count("|")
        header = header or n
        assert n == header, ln


def test_html_report(tmp_path):
    name = markdown.write_html(tmp_path / "report.html", _SUMMARY)
    page = (tmp_path / name).read_text(encoding="utf-8")
    tags = _Tags()
    tags.feed(page)
    assert tags.tags.count("table") == 3  # paper, values, choices
    assert tags.images == ["dynamics_branches.png"]
    assert 'class="system-message"' not in page and 'class="problematic"' not in page
    assert "a scene | with a bar" in page and "0.105096" in page
    assert json.dumps(_SUMMARY)  # the input is a summary.json as written


def test_result_reprs_are_short_with_units_and_errors():
    exp = truss.Experiment(rate=0.2, dalpha=1e-3, psi_a0=1e-3, method="fast")
    res = dynamics.simulate(exp)
    text = repr(res)
    assert "array(" not in text and len(text.splitlines()) <= 12
    assert "per t_osc" in text and f"{res.max_abs_psi_a:.7g} ± " in text
    env = dynamics.phase_envelope(exp, nphase=4)
    assert f"max|ψ_A| = {env.envelope:.7g}" in repr(env)
    crit = dynamics.critical_rate(exp.replace(rate=None, psi_a0=0.0, dalpha=0.0))
    text = repr(crit)
    assert "Trajectory" not in text and len(text.splitlines()) <= 8
    assert f"|μ̇|_c = {crit.rate:.7g} ± {crit.errors['rate']:.2g} per t_osc" in text
    assert "per t_osc²" in text


@pytest.mark.parametrize("value,text", [(0.1234567891, "0.123457"), (None, "—"), (True, "yes")])
def test_format_value(value, text):
    assert markdown.format_value(value) == text
