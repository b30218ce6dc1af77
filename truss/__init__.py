"""vmtruss: the double-mass von Mises truss for the snap-through of an imperfectly clamped arch.

Sub-packages (each re-exports its public API):

``truss.symbolic``
    SymPy derivation of the exact truss and its small-clamp-angle expansion (imports SymPy).
``truss.codegen``
    Generation of the numerical code of each model level; :func:`load_model`.
``truss.statics``
    Equilibria, stability, the pitchfork μ_c and the fold μ*, continuation, small oscillations.
``truss.dynamics``
    Unloading experiments (reference and compiled paths) and the critical unloading rate.
``truss.sweeps``
    Grids over rate, imperfection, precursor amplitude and phase, as labelled xarray datasets
    (in memory; zarr stores, NetCDF files and Dask executors with the ``sweeps`` extra).
``truss.rod``
    The discrete-elastic-rod model of the arch and the truss-versus-rod check.
``truss.scenes``
    TOML scene files of the main job (``vmtruss run``).
``truss.report``
    Rendering of computed results: figures, CSV tables, the Markdown report (imports matplotlib).
``truss.constants``
    The paper's named constants (``T_OSC = 9.477``, ``T_STAR = 0.108``, β, L0C, μ_c, μ*).
``truss.validation``
    Parameter checks shared by the API, the CLI and scene files (:class:`ParameterError`).
``truss.files``
    Atomic file writes and the provenance record of written results.

One :class:`Experiment` (``truss.Experiment``, frozen, with ``replace(...)``) describes an
unloading experiment and is carried through ``simulate``, ``critical_rate``, ``phase_envelope``,
``truss.sweeps.sweep`` and ``truss.rod.check``.

Conventions: natural time ``t̂ = α√(k/m)·t``; the paper's time ``t̃ = t̂/t_osc``; rates say their
unit (``time_unit="t_osc"`` or ``"natural"``); angles are multiples of the clamp angle α.
``import truss`` imports none of SymPy, Matplotlib, xarray, Dask, zarr or h5py: each is imported
by the function that needs it. Zarr sweep stores, NetCDF files and Dask executors need the
optional extra ``pip install "vmtruss[sweeps]"``.
"""

from ._version import __version__
from .codegen import load_model
from .dynamics import Experiment, critical_rate, phase_envelope, simulate
from .scenes import load_scene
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
    "load_scene",
    "phase_envelope",
    "simulate",
]
