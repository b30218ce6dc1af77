"""The report layer of the main job (``vmtruss run``): results to figures, CSV and Markdown.

The sections (:mod:`truss.sections`) return data (:class:`~truss.sections.StaticsStudy`,
:class:`~truss.sections.DynamicsStudy`, :class:`~truss.sections.AsymptoticsStudy`,
:class:`~truss.sections.RodStudy`); this package draws them.
One module per section (:mod:`~truss.report.dynamics`, :mod:`~truss.report.asymptotics`,
:mod:`~truss.report.rod`) writes that section's figures (matplotlib, on an Agg canvas; the
global backend is left alone) and CSV tables and returns its JSON-able summary;
:mod:`~truss.report.markdown` lays out ``report.md`` and :mod:`~truss.report.tables` writes CSV.
It imports only the public names of the other packages.
"""

from __future__ import annotations

from . import asymptotics, dynamics, markdown, rod, statics, tables

__all__ = [
    "asymptotics",
    "dynamics",
    "markdown",
    "rod",
    "statics",
    "tables",
    "write_section",
]


def write_section(name: str, study, outdir) -> dict:
    """Write the files of section ``name`` from its study into ``outdir``.

    Returns
    -------
    dict
        The section's JSON-able summary; ``files`` lists the files written.
    """
    module = {"statics": statics, "dynamics": dynamics, "asymptotics": asymptotics, "rod": rod}[
        name
    ]
    return module.write_report_section(study, outdir)
