"""The readable report of the main job: ``report.md`` and its HTML rendering ``report.html``.

The report is built as a short list of blocks (headings, paragraphs, tables, figures, links)
from the sections' JSON-able summaries, and rendered twice: to Markdown (``report.md``) and,
through reStructuredText and docutils, to a standalone HTML page (``report.html``). Each
section gets a one-line explanation, a table of its values with their units and meaning, a
table of the paper's values against the computed ones with the reason for each difference,
and its figures with captions. Keys the catalogue does not know are listed as they are.

:func:`report_header` and :func:`section_lines` keep the interface of the job
(:mod:`truss.job`); :func:`paper_table_lines` is the whole report's comparison table and
:func:`write_html` the HTML page of a written ``summary.json``.
"""

from __future__ import annotations

import math
import pathlib

from ._catalogue import CAPTIONS, FILES, KEYS, PAPER, SECTIONS

__all__ = [
    "choices_blocks",
    "choices_lines",
    "format_value",
    "paper_rows",
    "paper_table_lines",
    "report_blocks",
    "report_header",
    "section_lines",
    "to_markdown",
    "to_rst",
    "write_html",
]

#: Relative difference above which a computed value is flagged as not reproducing the paper's.
FLAG_ABOVE = 0.02


def format_value(value) -> str:
    """A value for the report: floats to 6 significant digits, lists inline, None as —."""
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, list | tuple):
        if len(value) > 8:
            return f"{len(value)} values, {format_value(value[0])} … {format_value(value[-1])}"
        return "[" + ", ".join(format_value(v) for v in value) + "]"
    if value is None:
        return "—"
    return str(value)


# ----------------------------------------------------------------------------- the blocks
# ("heading", level, text) | ("text", text) | ("table", header, rows) | ("figure", file, caption)
# | ("links", [(file, description)])


def _header_blocks(name: str, description: str) -> list:
    return [
        ("heading", 1, f"vmtruss results: scene {name}"),
        ("text", description),
        (
            "text",
            "Conventions: the truss's rates |μ̇| are per t_osc (the paper's time t̃ = t̂/t_osc, "
            "t̂ = α√(k/m)·t the natural time); the rod's are per t* = 0.108 L²√(ρA/B). The "
            "truss's angles ψ are multiples of the clamp angle α, the rod's θ are in rad. Every "
            "value below says its unit; summary.json holds them all at full precision, the CSV "
            "tables the curves behind the figures.",
        ),
    ]


def _leaves(result: dict, prefix: str = ""):
    """``(path, value)`` of the scalar and list values of a nested summary."""
    for key, value in result.items():
        if key in ("files", "choices", "seconds"):
            continue
        path = f"{prefix}.{key}" if prefix else key
        if isinstance(value, dict):
            yield from _leaves(value, path)
        elif isinstance(value, list) and value and all(isinstance(v, dict) for v in value):
            yield path, f"{len(value)} entries (see summary.json)"
        else:
            yield path, value


def _describe(section: str, path: str):
    """(label, unit, meaning) of a summary key, from the catalogue; the key itself otherwise."""
    head, _, tail = path.partition(".")
    entry = KEYS.get(section, {}).get(path) or KEYS.get(section, {}).get(head)
    if entry is None:
        return path, "", ""
    label, unit, meaning = entry
    if tail and path not in KEYS.get(section, {}):
        label = f"{label} ({tail})"
    return label, unit, meaning


def _value_rows(section: str, result: dict) -> list:
    rows = []
    for path, value in _leaves(result):
        label, unit, meaning = _describe(section, path)
        rows.append([label, format_value(value), unit, meaning])
    return rows


def _lookup(result: dict, path: str):
    node = result
    for part in path.split("."):
        if not isinstance(node, dict) or part not in node:
            return None
        node = node[part]
    return node if isinstance(node, int | float) and not isinstance(node, bool) else None


def paper_rows(sections: dict) -> list:
    """The paper's values against the computed ones: ``[quantity, paper, computed, difference,
    reason]`` for every catalogued comparison whose value the sections hold."""
    rows, seen = [], set()
    for section, path, label, paper, reason in PAPER:
        computed = _lookup(sections.get(section, {}), path)
        if computed is None or label in seen:
            continue  # a quantity computed by two sections is listed once, from the first
        seen.add(label)
        rel = (computed - paper) / paper
        mark = "**differs**" if abs(rel) > FLAG_ABOVE else "agrees"
        rows.append(
            [label, format_value(paper), format_value(computed), f"{rel:+.2%} ({mark})", reason]
        )
    return rows


_PAPER_HEADER = ["quantity", "paper", "computed", "difference", "why"]


def _section_blocks(name: str, result: dict, elapsed: float, *, compare: bool = True) -> list:
    title, explanation = SECTIONS.get(name, (name, ""))
    blocks = [("heading", 2, title)]
    text = f"{explanation} Computed in {elapsed:.1f} s.".strip()
    blocks.append(("text", text))
    rows = _value_rows(name, result)
    if rows:
        blocks.append(("table", ["quantity", "value", "unit", "meaning"], rows))
    comparison = paper_rows({name: result}) if compare else []
    if comparison:
        blocks.append(("heading", 3, "Against the paper"))
        blocks.append(("table", _PAPER_HEADER, comparison))
    figures = [f for f in result.get("files", []) if str(f).endswith(".png")]
    for f in figures:
        blocks.append(("figure", f, CAPTIONS.get(f, f)))
    others = [f for f in result.get("files", []) if not str(f).endswith(".png")]
    if others:
        blocks.append(("heading", 3, "Tables"))
        blocks.append(("links", [(f, FILES.get(f, "")) for f in others]))
    return blocks


# ----------------------------------------------------------------------------- Markdown


def _md_cell(text) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def to_markdown(blocks: list) -> list[str]:
    """Markdown lines of the blocks."""
    lines: list[str] = []
    for block in blocks:
        kind = block[0]
        if kind == "heading":
            lines += ["#" * block[1] + " " + block[2], ""]
        elif kind == "text":
            lines += [block[1], ""]
        elif kind == "table":
            header, rows = block[1], block[2]
            lines.append("| " + " | ".join(header) + " |")
            lines.append("|" + " --- |" * len(header))
            lines += ["| " + " | ".join(_md_cell(c) for c in row) + " |" for row in rows]
            lines.append("")
        elif kind == "figure":
            lines += [f"![{block[2]}]({block[1]})", "", f"*{block[2]}*", ""]
        elif kind == "links":
            lines += [f"- [{f}]({f}){': ' + d if d else ''}" for f, d in block[1]]
            lines.append("")
    return lines


# ----------------------------------------------------------------------------- reST / HTML


def _rst_text(text) -> str:
    """Inline text safe for reST (no markup of its own; **x** kept as strong emphasis)."""
    text = str(text)
    for ch in ("\\", "`", "|", "_", "<", ">", "[", "]"):
        text = text.replace(ch, "\\" + ch)
    text = text.replace("*", "\\*").replace("\\*\\*", "**")
    return text


def to_rst(blocks: list) -> str:
    """reStructuredText of the blocks (for docutils)."""
    marks = {1: "=", 2: "-", 3: "~"}
    out: list[str] = []
    for block in blocks:
        kind = block[0]
        if kind == "heading":
            text = _rst_text(block[2])
            out += [text, marks[block[1]] * len(text), ""]
        elif kind == "text":
            out += [_rst_text(block[1]), ""]
        elif kind == "table":
            header, rows = block[1], block[2]
            out += [".. list-table::", "   :header-rows: 1", ""]
            for row in [header, *rows]:
                cells = [_rst_text(c) if str(c).strip() else "\\ " for c in row]
                out.append(f"   * - {cells[0]}")
                out += [f"     - {c}" for c in cells[1:]]
            out.append("")
        elif kind == "figure":
            out += [
                f".. figure:: {block[1]}",
                "   :width: 90%",
                "",
                f"   {_rst_text(block[2])}",
                "",
            ]
        elif kind == "links":
            for f, d in block[1]:
                out.append(f"- `{f} <{f}>`__" + (f": {_rst_text(d)}" if d else ""))
            out.append("")
    return "\n".join(out)


def report_blocks(summary: dict) -> list:
    """The blocks of the whole report from a ``summary.json`` dict."""
    blocks = _header_blocks(summary.get("scene", ""), summary.get("description", ""))
    sections = summary.get("sections", {})
    comparison = paper_rows(sections)
    if comparison:
        blocks.append(("heading", 2, "The paper against this run"))
        blocks.append(("text", _PAPER_TEXT))
        blocks.append(("table", _PAPER_HEADER, comparison))
    for name, result in sections.items():
        seconds = float(result.get("seconds", math.nan))
        blocks += _section_blocks(name, result, seconds, compare=not comparison)
    blocks += choices_blocks(summary.get("choices") or [])
    return blocks


_CHOICES_HEADER = [
    "section",
    "quantity",
    "model",
    "method",
    "tolerance",
    "error estimate",
    "target",
    "verified",
    "seconds",
    "reason",
]


def _verified(c: dict) -> str:
    ver = c.get("verification")
    if not ver:
        return "—"
    if ver.get("against") is None:
        return "no rung above"
    state = {True: "yes", False: "no", None: "not possible"}[ver.get("passed")]
    return f"{state} (against {ver['against']})"


def _short(x) -> str:
    return "—" if x is None else f"{x:.2g}"


def choices_blocks(choices: list) -> list:
    """The table "How each number was obtained" of the summary's ``choices`` (objects with
    ``quantity, model, method, tolerance, error_estimate, seconds, reason``); [] if none."""
    if not choices:
        return []
    rows = [
        [
            c.get("section", ""),
            c.get("quantity", ""),
            c.get("model", ""),
            c.get("method", ""),
            _short(c.get("tolerance")),
            _short(c.get("error_estimate")),
            _short(c.get("target")),
            _verified(c),
            _short(c.get("seconds")),
            c.get("reason", ""),
        ]
        for c in choices
    ]
    text = (
        "For each quantity: the model rung and method used, the integration tolerance, the "
        "estimated relative error (integration plus model error against the next rung up), the "
        "accuracy target, whether a sample was verified on the next rung up, the wall time (s) "
        "and why this choice was made (the rungs tried and why they were left)."
    )
    return [
        ("heading", 2, "How each number was obtained"),
        ("text", text),
        ("table", _CHOICES_HEADER, rows),
    ]


def choices_lines(choices: list) -> list[str]:
    """Markdown lines of :func:`choices_blocks`."""
    return to_markdown(choices_blocks(choices))


_PAPER_TEXT = (
    "Each value the paper prints that this run computes, the relative difference (flagged when "
    f"it exceeds {FLAG_ABOVE:.0%}) and the reason for it; the evidence is in the documentation's "
    "reproduction notes."
)


def write_html(path, summary: dict) -> str:
    """Write the report of ``summary`` (a ``summary.json`` dict) as a standalone HTML page
    (docutils' ``html5`` writer; figures referenced by their file names, so the page belongs
    in the results folder). A markup problem shows in the page as a docutils system message
    (``report_level`` 2), never as a failed run. Returns the file name."""
    from docutils.core import publish_string  # lazy: only the HTML report needs docutils

    path = pathlib.Path(path)
    rst = to_rst(report_blocks(summary))
    settings = {
        "report_level": 2,
        "warning_stream": False,  # problems are shown in the page, not on stderr
        "halt_level": 5,
        "embed_stylesheet": True,
        "output_encoding": "utf-8",
        "file_insertion_enabled": False,
        "raw_enabled": False,
    }
    html = publish_string(rst, writer="html5", settings_overrides=settings)
    path.write_bytes(html)
    return path.name


# ----------------------------------------------------------------------------- the job's API


def report_header(name: str, description: str) -> list[str]:
    """The title, description and conventions lines of the report of scene ``name``."""
    return to_markdown(_header_blocks(name, description))


def section_lines(name: str, result: dict, elapsed: float, *, compare: bool = True) -> list[str]:
    """The lines of one section: explanation, its values with units and meanings, the paper's
    values against the computed ones (unless ``compare=False``, when the report holds the
    table of :func:`paper_table_lines`), its figures with captions and links to its tables."""
    return to_markdown(_section_blocks(name, result, elapsed, compare=compare))


def paper_table_lines(sections: dict) -> list[str]:
    """The report-wide table of the paper's values against this run's (``summary["sections"]``);
    empty if no section holds a compared value."""
    rows = paper_rows(sections)
    if not rows:
        return []
    blocks = [
        ("heading", 2, "The paper against this run"),
        ("text", _PAPER_TEXT),
        ("table", _PAPER_HEADER, rows),
    ]
    return to_markdown(blocks)
