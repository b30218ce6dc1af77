"""The critical parabolic-cylinder equation of the truss at the critical unloading rate.

At the critical rate |μ̇|_c the coefficient 2f of ψ_A in the reduced truss equation touches zero
quadratically in time; locally ψ_A = δα̂ ψ̃(τ) with ψ̃'' = c − τ²ψ̃ (the paper's Section "Simple
model" and Appendix A). This package solves that equation exactly (parabolic cylinder functions
D_{−1/2}((±1+i)τ) and hypergeometric/Lommel particular solutions, mpmath at explicit precision)
and numerically (mpmath Taylor ODE, SciPy DOP853), extracts the temporal maxima and the
phase-optimal maximum of ψ̃ = φ_δα̂ + γ φ_osc, and compares with the truss.

τ is the dimensionless time of the critical equation: τ = (t_osc² κ)^{1/4} (t − t*) with t in
units of t_osc (see :class:`CriticalEquation`).
"""

from ._compare import compare_trajectory, growth_vs_gamma, quadratic_f_error
from ._constants import PAPER_VALUES, PaperValues
from ._float64 import FLOAT64_FLOOR, Float64Solution
from ._maxima import SOLUTION_METHODS, Extremum, envelope, phase_optimal_max, solution, temporal_max
from ._ode import solve_dop853, solve_mpmath
from ._precision import MAX_DIGITS, MIN_DIGITS, cancellation_digits, confirm, working_dps
from ._scaling import CriticalEquation
from ._series import slow_series, slow_series_coefficients
from ._solution import (
    BASES,
    CONVENTIONS,
    CriticalSolution,
    initial_data,
    osc_coefficients,
    paper_osc_coefficients,
)
from ._study import max_psi_vs_gamma, maxima_vs_tau_i

__all__ = [
    "BASES",
    "CONVENTIONS",
    "CriticalEquation",
    "CriticalSolution",
    "Extremum",
    "FLOAT64_FLOOR",
    "Float64Solution",
    "SOLUTION_METHODS",
    "MAX_DIGITS",
    "MIN_DIGITS",
    "PAPER_VALUES",
    "PaperValues",
    "cancellation_digits",
    "compare_trajectory",
    "confirm",
    "envelope",
    "growth_vs_gamma",
    "initial_data",
    "max_psi_vs_gamma",
    "maxima_vs_tau_i",
    "osc_coefficients",
    "paper_osc_coefficients",
    "phase_optimal_max",
    "quadratic_f_error",
    "slow_series",
    "solution",
    "slow_series_coefficients",
    "solve_dop853",
    "solve_mpmath",
    "temporal_max",
    "working_dps",
]
