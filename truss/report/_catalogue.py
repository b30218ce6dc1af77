"""What the run report says about each value, figure and table: labels, units, one-line
meanings, captions, and the paper's printed values with the reason each one differs.

The reasons summarise the documentation's reproduction notes (``docs/reproduction/*.rst``),
where the evidence and the commands that re-check it are.
"""

from __future__ import annotations

from asymptotics import PAPER_VALUES

from ..constants import MU_C, MU_STAR, T_OSC

#: section → (title, one-line explanation)
SECTIONS = {
    "statics": (
        "Statics of the truss",
        "The critical points of the perfect truss: the pitchfork μ_c where the inverted state "
        "loses stability to the antisymmetric mode and the fold μ* of the symmetric branch.",
    ),
    "dynamics": (
        "Unloading dynamics of the truss",
        "Equilibria, the critical unloading rate |μ̇|_c of each start protocol (the rate at "
        "which the antisymmetric stiffness f just touches zero along the trajectory) and the "
        "growth of the asymmetry against the rate.",
    ),
    "asymptotics": (
        "The critical parabolic-cylinder equation",
        "At the critical rate ψ_A = δα̂ ψ̃(τ) with ψ̃'' = c − τ²ψ̃ near the critical instant; its "
        "closed-form solutions, their maxima against γ = ψ_A⁰/δα̂ and against the start τ_i, "
        "and the comparison with the truss.",
    ),
    "rod": (
        "The truss against the rod",
        "The discrete-elastic-rod arch run in the matched scenarios (same α, δα̂, μ0, rate per "
        "t* = per t_osc, sudden start of both ends): thresholds, amplification and growth.",
    ),
}

_NAT = "natural time"
_PER_TOSC = "per t_osc"

#: section → key (or dotted path) → (label, unit, meaning)
KEYS = {
    "statics": {
        "alpha": ("α", "rad", "clamp angle of the model level used (None: the α → 0 limit)"),
        "model": ("model", "", "model level of the critical points"),
        "mu_c": ("μ_c", "", "pitchfork: the inverted state loses stability"),
        "mu_star": ("μ*", "", "fold of the symmetric branch"),
        "t_osc": ("t_osc", _NAT, "symmetric period of the natural state at μ = 1/4"),
    },
    "dynamics": {
        "mu_c": ("μ_c", "", "pitchfork of the perfect truss (closed form)"),
        "mu_star": ("μ*", "", "fold of the symmetric branch (closed form)"),
        "t_osc_computed": (
            "t_osc computed",
            _NAT,
            "symmetric period of the natural state at μ = 1/4; the rates use the scene's t_osc",
        ),
        "rate_c_per_t_osc": ("|μ̇|_c", _PER_TOSC, "critical unloading rate, per start protocol"),
        "kappa_per_t_osc2": (
            "κ = f''(t*)",
            "per t_osc²",
            "curvature of f at the critical instant, per start protocol",
        ),
        "c": ("c = a0 t_osc/√κ", "", "forcing of the critical equation, per start protocol"),
        "curves_method": ("method", "", "integration path of the amplification curves"),
    },
    "asymptotics": {
        "c": ("c", "", "forcing of the critical equation used"),
        "c_source": ("source of c", "", "truss: from its critical trajectory; paper: 0.385"),
        "c_paper": ("c printed", "", "the paper's value"),
        "convention": ("initial data", "", "convention of the data at τ = −τ_i"),
        "protocol": ("protocol", "", "start protocol of the critical trajectory"),
        "mu0": ("μ0", "", "start of the critical trajectory"),
        "rate_c": ("|μ̇|_c", _PER_TOSC, "critical rate of that trajectory"),
        "kappa": ("κ", "per t_osc²", "f''(t*) of that trajectory"),
        "time_scale": ("(t_osc²κ)^¼", "per t_osc", "τ = (t_osc²κ)^¼ (t − t*)"),
        "tau_i_figure": ("τ_i of the figure", "τ", "start of the solutions drawn"),
        "argmax_phi_da": ("argmax φ_δα̂", "τ", "time of the maximum of φ_δα̂"),
        "max_phi_da": ("max φ_δα̂", "", "maximum of the imperfection's part"),
        "argmax_phi_osc": ("argmax |φ_osc|", "τ", "time of the maximum of |φ_osc|"),
        "max_abs_phi_osc": ("max |φ_osc|", "", "maximum of the precursor's part"),
        "envelope_phi_osc_start": ("envelope of |φ_osc| at the start", "", "amplitude envelope"),
        "envelope_phi_osc_at_argmax": ("envelope of |φ_osc| at its argmax", "", ""),
        "argmax_slow": ("argmax of the slow solution", "τ", "τ_i → ∞ limit of argmax φ_δα̂"),
        "max_slow": ("max of the slow solution", "", "τ_i → ∞ limit of max φ_δα̂"),
        "max_psi": ("max ψ̃", "", "phase-optimal maximum for each γ"),
        "gammas": ("γ", "", "γ = ψ_A⁰/δα̂ of the scan"),
        "slope_max_psi_vs_gamma": ("d max ψ̃ / dγ", "", "slope of the line in γ (Fig. 6b)"),
        "tau_i_truss": ("τ_i of the truss", "τ", "the truss's start in the critical time τ"),
        "max_truss_over_dalpha": ("max ψ_A/δα̂, truss", "", "the truss's maximum"),
        "max_local_same_data": (
            "max ψ̃, truss's data",
            "",
            "critical equation from the truss's start",
        ),
        "truss_first_peak_tau": ("first peak of the truss", "τ", ""),
        "truss_first_peak": ("first peak ψ_A/δα̂, truss", "", "to compare with max φ_δα̂"),
        "tau_snap_truss": ("snap of the truss", "τ", ""),
        "q_at_start": (
            "2f/√κ̂ at the start",
            "",
            "exact coefficient where the local theory puts τ_i²",
        ),
        "tau_i_squared": ("τ_i²", "", "the local theory's value of the same"),
        "q_error_max_abs_tau_le_1": (
            "error of f ≈ quadratic, |τ| ≤ 1",
            "",
            "largest error of the local (quadratic) approximation of 2f/√κ̂ near t*",
        ),
    },
    "rod": {
        "statics.rod.mu_c": ("μ_c, rod", "", "pitchfork of the discrete rod (finite α)"),
        "statics.rod.mu_star": ("μ*, rod", "", "fold of the discrete rod"),
        "statics.truss.mu_c": ("μ_c, truss", "", "pitchfork of the truss"),
        "statics.truss.mu_star": ("μ*, truss", "", "fold of the truss"),
        "statics.shallow_closed_form.mu_c": ("μ_c, shallow arch", "", "closed form, exactly 1/4"),
        "statics.shallow_closed_form.mu_star": ("μ*, shallow arch", "", "closed form"),
        "summary.mu_snap_rod_minus_truss": ("μ_snap rod − truss", "", "at each rate of the check"),
        "statics": ("thresholds", "", "μ_c and μ* of the rod, the truss and the shallow arch"),
        "mapping_c": ("c in θ ≈ c α ψ_A", "", "static map of the truss's ψ_A to the rod's θ"),
        "truss_available": ("truss compared", "", ""),
        "summary": ("rod / truss", "", "ratio of the rod's to the truss's value over the rates"),
        "demo": ("demonstration runs", "", "θ(t), h(t) of the rod (figure)"),
    },
}

#: figure file → caption
CAPTIONS = {
    "dynamics_branches.png": "Inverted equilibrium branches of the quartic truss for several "
    "imperfections δα̂ (x: fold, o: branch point); an imperfection unfolds the pitchfork.",
    "dynamics_critical_rate_vs_mu0.png": "Critical unloading rate |μ̇|_c (per t_osc) and κ "
    "(per t_osc²) against the start μ0 for each start protocol; the adiabatic one is flat.",
    "dynamics_amplification.png": "Growth G = max|ψ_A|/δα̂ (phase envelope) against the rate "
    "(per t_osc) for each δα̂ and γ; the dotted line is the critical rate.",
    "asymptotics_solutions.png": "φ_δα̂, φ_osc and ψ̃ = φ_δα̂ + γφ_osc of the critical "
    "equation against τ, with their maxima (the paper's Fig. 6a).",
    "asymptotics_tau_i.png": "Times and values of the maxima against the start τ_i, for both "
    "conventions of the initial slope; dotted: the paper's 1.41 and 1.17.",
    "asymptotics_max_vs_gamma.png": "Phase-optimal max ψ̃ against γ = ψ_A⁰/δα̂ (the paper's "
    "Fig. 6b), with the truss where compared.",
    "asymptotics_local.png": "Left: the exact coefficient 2f/√κ̂ against its quadratic "
    "approximation τ². Right: the truss's ψ_A/δα̂ against the critical equation.",
    "rod_theta_h.png": "The rod's midpoint angle θ (rad) and height h/(αL) against μ for the "
    "demonstration rates (per t*), no precursor (the paper's Fig. 1c).",
    "rod_check.png": "Amplification 𝒜 (δα̂ = 0) and growth G against the rate, rod and "
    "truss (the truss's G mapped by the static factor c).",
}

#: table file → what it holds
FILES = {
    "statics.csv": "critical points of the statics section",
    "dynamics_statics.csv": "critical points and small-oscillation periods (natural time)",
    "dynamics_critical_rate.csv": "critical rate, κ and c per protocol, in both time units",
    "dynamics_critical_rate_vs_mu0.csv": "the curves of the critical-rate figure",
    "dynamics_amplification.csv": "the curves of the amplification figure, with best phases",
    "asymptotics_tau_i.csv": "maxima against τ_i, both conventions",
    "asymptotics_gamma.csv": "maxima against γ, with the truss",
    "asymptotics_local.csv": "exact and quadratic coefficient against τ",
    "rod_statics.csv": "thresholds of the rod, the truss and the shallow arch",
    "rod_amplification.csv": "𝒜 against the rate, rod and truss",
    "rod_growth.csv": "G against the rate, rod and truss",
    "rod_theta_max_vs_theta_osc.csv": "θ_max against θ_osc at fixed rate and δα̂",
}

_DYN = "see the reproduction notes, dynamics"
#: (section, dotted path, quantity, paper's value, why they differ)
PAPER = [
    (
        "statics",
        "mu_c",
        "μ_c",
        MU_C,
        "1/4 is the shallow arch's closed form; the truss at the "
        "printed β, L0C has its own μ_c (" + _DYN + ")",
    ),
    (
        "statics",
        "mu_star",
        "μ*",
        MU_STAR,
        "0.247 is the arch's fold 0.24705 rounded; β and L0C "
        "were calibrated to it to three digits, the truss's own fold differs",
    ),
    (
        "statics",
        "t_osc",
        "t_osc (natural time)",
        T_OSC,
        "computed as the symmetric period of "
        "the natural state at μ = 1/4; the printed 9.477 is not its rounding (" + _DYN + ")",
    ),
    (
        "dynamics",
        "mu_c",
        "μ_c",
        MU_C,
        "1/4 is the shallow arch's closed form; the truss at the "
        "printed β, L0C has its own μ_c (" + _DYN + ")",
    ),
    (
        "dynamics",
        "mu_star",
        "μ*",
        MU_STAR,
        "0.247 is the arch's fold 0.24705 rounded; β and L0C were calibrated to it to three digits",
    ),
    (
        "dynamics",
        "t_osc_computed",
        "t_osc (natural time)",
        T_OSC,
        "the symmetric period of "
        "the natural state at μ = 1/4; the printed 9.477 is not its rounding",
    ),
    (
        "dynamics",
        "rate_c_per_t_osc.adiabatic",
        "|μ̇|_c (per t_osc, adiabatic start)",
        PAPER_VALUES.rate_c,
        "not reproduced in any protocol or time unit: κ/|μ̇|_c², "
        "independent of the time unit, is ≈ 74 computed and 0.89 printed (" + _DYN + ")",
    ),
    (
        "dynamics",
        "kappa_per_t_osc2.adiabatic",
        "κ (per t_osc², adiabatic start)",
        PAPER_VALUES.kappa,
        "the printed κ does not fit c = a0 t_osc/√κ at the printed β; it is "
        "what the truss gives for β ≈ 0.1104–0.1105",
    ),
    (
        "dynamics",
        "c.adiabatic",
        "c (adiabatic start)",
        PAPER_VALUES.c,
        "reproduced to the printed digits",
    ),
    (
        "asymptotics",
        "c",
        "c",
        PAPER_VALUES.c,
        "from the truss's critical trajectory; the printed value is rounded",
    ),
    (
        "asymptotics",
        "argmax_phi_da",
        "argmax φ_δα̂ (τ)",
        PAPER_VALUES.argmax_phi_da,
        "depends on τ_i and on the convention of the initial slope; 1.41 holds only at particular "
        "τ_i (see the reproduction notes, asymptotics)",
    ),
    (
        "asymptotics",
        "argmax_phi_osc",
        "argmax |φ_osc| (τ)",
        PAPER_VALUES.argmax_phi_osc,
        "oscillates with τ_i; 1.17 holds only at particular τ_i (reproduction notes, asymptotics)",
    ),
    (
        "rod",
        "statics.rod.mu_c",
        "μ_c of the rod",
        MU_C,
        "the discrete rod (finite α, finite nodes) against the shallow arch's exact 1/4",
    ),
    (
        "rod",
        "statics.rod.mu_star",
        "μ* of the rod",
        MU_STAR,
        "the discrete rod against the printed (rounded) fold of the shallow arch, 0.24705",
    ),
]
