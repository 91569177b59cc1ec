"""The mechanical model: the chain of rhombus units, its linear models, batched frequencies.

Submodules (imported where used, so that ``import cellact.dynamics`` is cheap):
``parameters`` (unit parameters and the unit cell), ``chain`` (the O(N) nonlinear chain
model), ``symbolic`` (the SymPy reference), ``formulations`` (derived and paper
linearisations), ``linear`` (M, C, K and state space), ``damping``, ``uniform_chain``
(closed-form modes), ``batched`` (frequencies and zeros of many designs at once),
``electromechanics`` (the stack's electrical port: charge, blocked capacitance, admittance),
``hysteresis`` (the Prandtl–Ishlinskii operator, its inverse, creep).
"""

__all__ = ["parameters", "chain", "symbolic", "formulations", "linear", "damping",
           "uniform_chain", "batched", "electromechanics", "hysteresis"]
