"""The Markdown report of the main job (``report.md``): a header and one part per section."""

from __future__ import annotations

__all__ = ["format_value", "report_header", "section_lines"]


def format_value(value) -> str:
    """A value for the Markdown report: floats to 6 significant digits, lists inline."""
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, list | tuple):
        return "[" + ", ".join(format_value(v) for v in value) + "]"
    if value is None:
        return "—"
    return str(value)


def report_header(name: str, description: str) -> list[str]:
    """The title and description lines of the report of scene ``name``."""
    return [f"# vmtruss results: scene `{name}`", "", description, ""]


def _items(result: dict, depth: int = 0) -> list[str]:
    lines = []
    for key, value in result.items():
        if key == "files":
            continue
        pad = "  " * depth
        if isinstance(value, dict):
            lines.append(f"{pad}- **{key}**:")
            lines += _items(value, depth + 1)
        elif isinstance(value, list) and value and all(isinstance(v, dict) for v in value):
            lines.append(f"{pad}- **{key}**: {len(value)} entries (see summary.json)")
        else:
            lines.append(f"{pad}- **{key}**: {format_value(value)}")
    return lines


def section_lines(name: str, result: dict, elapsed: float) -> list[str]:
    """The lines of one section: its summary values (nested lists), then its files (figures
    inline, tables as links)."""
    lines = [f"## {name}", "", f"(computed in {elapsed:.1f} s; full values in summary.json)", ""]
    lines += _items(result)
    lines.append("")
    for f in result.get("files", []):
        if str(f).endswith(".png"):
            lines += [f"![{f}]({f})", ""]
        else:
            lines.append(f"- [{f}]({f})")
    lines.append("")
    return lines
