"""Figures drawn off-screen (Agg canvas), without pyplot and without changing the global backend."""

from __future__ import annotations

import pathlib

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

__all__ = ["new_figure", "save_figure"]


def new_figure(figsize: tuple[float, float], ncols: int = 1):
    """A figure of ``ncols`` axes side by side on an Agg canvas; returns ``(figure, axes)``."""
    fig = Figure(figsize=figsize)
    FigureCanvasAgg(fig)
    return fig, fig.subplots(1, ncols)


def save_figure(fig: Figure, path: pathlib.Path, dpi: int) -> str:
    """Lay out and write ``fig`` to ``path``; return the file name."""
    fig.tight_layout()
    fig.savefig(path, dpi=dpi)
    return path.name
