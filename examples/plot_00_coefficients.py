"""
The reduced energy and its coefficients
=======================================

SymPy derives the truss energy from its exact geometry and expands it for small clamp angle α.
Here we print the coefficients a0…a4, b1…b4 as exact expressions in β and L0C, evaluate them at
the paper's parameters, and compare with the formulas printed in the paper (which they equal,
with b1's ``L_{0c}`` read as ``L_{0C}``; see the reproduction notes).
"""

import sympy as sp

from truss import symbolic
from truss.codegen import load_coefficients

coeffs = symbolic.coefficients()
numeric = load_coefficients().coefficients(0.110, 0.655)
for name, expr in coeffs.items():
    value = f"= {numeric[name]:.6f}" if name in numeric else "(depends on mu, dalpha)"
    print(f"{name:>3} = {sp.sstr(expr):<50} {value}")

# %%
# The reduced energy in ψ_S, ψ_A (units of k l0² α⁴), in the toolkit's sign convention
# ψ_A = (θ_L − θ_R)/α, in which the paper's equation dyn2B holds as printed:
print(symbolic.reduced_energy())
