"""Parameter sweeps of the truss and rod unloading experiments, at any scale.

Grids over the unloading rate, the imperfection ``δα̂``, the precursor amplitude (``γ`` or
``ψ_A⁰`` for the truss, the pulse force for the rod) and its phase. A sweep is one
:class:`SweepDefinition` (model, template, axes; hashed canonically), computed block by block
(:func:`run_sweep`) on an executor — local threads or processes (default), or a Dask cluster
(:func:`as_executor`: ``"local:N"``, ``"tcp://HOST:PORT"``) — into a resumable zarr store
(``out=``; :func:`open_sweep`, :func:`export_netcdf`) or in memory. :func:`sweep` and
:func:`rod_sweep` return labelled :class:`xarray.Dataset` objects with units in their
``attrs``.

Rates are per ``time_unit``: ``"t_osc"`` (default, the paper's ``t̃ = t̂/t_osc``) or
``"natural"`` (``t̂ = α √(k/m) t``) for the truss, per t* for the rod; phases are in radians.

In-memory sweeps need only the core install. Zarr stores, NetCDF files and Dask executors need
the optional libraries of the ``sweeps`` extra (``pip install "vmtruss[sweeps]"``), imported
only when asked for; without them the call raises :class:`MissingExtraError` (a
:class:`~truss.ParameterError`) naming the extra, before anything is computed. A sweep of more
points than its budget (``max_points``, :data:`MAX_POINTS`) is refused before anything is
allocated.
"""

from ._budget import MAX_POINTS
from ._definition import RodTemplate, SweepDefinition
from ._engine import SweepRun, run_sweep
from ._envelope import growth_surface, max_over_phase
from ._executors import DaskExecutor, LocalExecutor, as_executor
from ._extras import MissingExtraError
from ._grid import parse_grid, phase_grid
from ._io import export_netcdf, load_netcdf, save_netcdf
from ._memory import MemoryStore
from ._run import SWEEP_DEFAULTS, rod_definition, rod_sweep, sweep, truss_definition
from ._store import SweepStore, open_sweep

__all__ = [
    "MAX_POINTS",
    "SWEEP_DEFAULTS",
    "DaskExecutor",
    "LocalExecutor",
    "MemoryStore",
    "MissingExtraError",
    "RodTemplate",
    "SweepDefinition",
    "SweepRun",
    "SweepStore",
    "as_executor",
    "export_netcdf",
    "growth_surface",
    "load_netcdf",
    "open_sweep",
    "parse_grid",
    "max_over_phase",
    "phase_grid",
    "rod_definition",
    "rod_sweep",
    "run_sweep",
    "save_netcdf",
    "sweep",
    "truss_definition",
]
