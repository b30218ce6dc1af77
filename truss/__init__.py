"""vmtruss: the double-mass von Mises truss for the snap-through of an imperfectly clamped arch.

The packages, in layers from the bottom up (a module imports only from its own layer or below):

1. ``truss.constants``, ``truss.validation``, ``truss.files`` — the paper's named constants
   (``T_OSC = 9.477``, ``T_STAR = 0.108``, β, L0C, μ_c, μ*), the parameter checks shared by the
   API, the CLI and scene files (:class:`ParameterError`), atomic file writes and the
   provenance record of written results.
2. ``truss.symbolic`` — SymPy derivation of the exact truss and its small-clamp-angle
   expansion (imports SymPy).
3. ``truss.codegen`` — generation of the numerical code of each model level, and access to it
   (:func:`load_model`).
4. ``truss.statics`` — equilibria, stability, the pitchfork μ_c and the fold μ*, continuation,
   small oscillations.
5. ``truss.dynamics`` — unloading experiments (reference and compiled paths) and the critical
   unloading rate.
6. ``asymptotics`` (top-level), ``truss.rod``, ``truss.sweeps`` — the critical
   parabolic-cylinder equation; the discrete-elastic-rod model of the arch and the
   truss-versus-rod check; grids over rate, imperfection, precursor and phase.
7. ``truss.engine`` — the model ladder and the engine that picks a rung for an accuracy
   target (pure: it imports none of the above).
8. ``truss.sections``, ``truss.measurement`` — the sections of the main job and the quantities
   they ask the engine for; the offline measurement of the engine's error models.
   ``truss.scenes`` — TOML scene files of the main job.
9. ``truss.report`` — rendering of computed results: figures, CSV tables, the Markdown report
   (imports matplotlib); ``truss.job`` — the main job; ``truss.cli`` — ``vmtruss``.

One :class:`Experiment` (``truss.Experiment``, frozen, with ``replace(...)``) describes an
unloading experiment and is carried through ``simulate``, ``critical_rate``, ``phase_envelope``,
``truss.sweeps.sweep`` and ``truss.rod.compare_with_truss``.

Conventions: natural time ``t̂ = α√(k/m)·t``; the paper's time ``t̃ = t̂/t_osc``; rates say their
unit (``time_unit="t_osc"`` or ``"natural"``); angles are multiples of the clamp angle α.
``import truss`` imports none of SymPy, Matplotlib, xarray, Dask, zarr or h5py: each is imported
by the function that needs it. Zarr sweep stores, NetCDF files and Dask executors need the
optional extra ``pip install "vmtruss[sweeps]"``.
"""

from ._version import __version__
from .codegen import load_model
from .dynamics import Experiment, critical_rate, phase_envelope, simulate
from .statics import critical_points, equilibrium
from .validation import ParameterError

__all__ = [
    "Experiment",
    "ParameterError",
    "__version__",
    "critical_points",
    "critical_rate",
    "equilibrium",
    "load_model",
    "phase_envelope",
    "simulate",
]
