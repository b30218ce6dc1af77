"""Parameter sweeps of the truss unloading experiments.

Grids over the unloading rate, the imperfection ``δα̂``, the precursor amplitude (``γ`` or
``ψ_A⁰``) and its phase, run on the local cores (compiled C++ threads, or a process pool for the
SciPy reference path), returned as labelled :class:`xarray.Dataset` objects with units in their
``attrs`` and saved to NetCDF (h5netcdf engine, atomic writes).

Rates are per ``time_unit``: ``"t_osc"`` (default, the paper's ``t̃ = t̂/t_osc``) or
``"natural"`` (``t̂ = α √(k/m) t``); phases are in radians.
"""

from ._envelope import growth_surface, phase_envelope
from ._grid import parse_grid, phase_grid
from ._io import load_netcdf, save_netcdf
from ._run import METHODS, SWEEP_DEFAULTS, sweep

__all__ = [
    "METHODS",
    "SWEEP_DEFAULTS",
    "growth_surface",
    "load_netcdf",
    "parse_grid",
    "phase_envelope",
    "phase_grid",
    "save_netcdf",
    "sweep",
]
