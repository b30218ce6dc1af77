"""The work-precision figure of ``vmtruss bench``: time per run against error, log-log."""

from __future__ import annotations

import math
import pathlib

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg

from ._figures import new_figure, save_figure

__all__ = ["figure_suffixes", "work_precision_figure"]


def figure_suffixes() -> tuple[str, ...]:
    """The file suffixes of the figure formats matplotlib's Agg canvas writes."""
    return tuple(f".{ext}" for ext in FigureCanvasAgg.get_supported_filetypes())


def work_precision_figure(rows: list[dict], out) -> str:
    """Write the figure to ``out``: one panel per quantity, one line per (path, model); errors
    below 1e-16 are drawn at 1e-16. Returns the file name."""
    quantities = list(dict.fromkeys(r["quantity"] for r in rows))
    fig, axes = new_figure((5.0 * len(quantities), 4.0), len(quantities))
    axes = np.atleast_1d(axes)
    for ax, q in zip(axes, quantities, strict=True):
        keys = list(
            dict.fromkeys(
                (r["path"], r["model"], r.get("nodes")) for r in rows if r["quantity"] == q
            )
        )
        for path, model, nodes in keys:
            sel = [
                r for r in rows if (r["path"], r["model"], r.get("nodes")) == (path, model, nodes)
            ]
            sel.sort(key=lambda r: r["tolerance"], reverse=True)
            label = f"{path} ({model})" + (f", {nodes} nodes" if nodes else "")
            ax.loglog(
                [max(r["error"], 1e-16) for r in sel],
                [r["seconds"] for r in sel],
                "o-",
                label=label,
            )
        ax.set_xlabel("relative error against the converged reference")
        ax.set_ylabel("seconds per run (median)")
        ax.set_title(q)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
        if not all(math.isfinite(r["error"]) for r in rows):
            raise ValueError("non-finite error in the work-precision rows")
    return save_figure(fig, pathlib.Path(out), 120)
