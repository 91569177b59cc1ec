"""Figures (matplotlib, object API: no global pyplot state).

Each function takes results and returns a ``matplotlib.figure.Figure``; none computes
physics. Submodules (imported where used, so that ``import cellact.plots`` does not import
matplotlib): ``statics`` (stroke against voltage), ``rhombus`` (a layer at rest and at full
stroke), ``dynamics`` (Bode plots, mode shapes, time responses), ``sweep`` (parameter
studies), ``control`` (loops, closed-loop steps, the resonant drive), ``identify``
(measured FRF and the fit over it), ``transducer`` (admittance, power and efficiency),
``hysteresis`` (measured, fitted and compensated loops).
"""

__all__ = ["statics", "rhombus", "dynamics", "sweep", "control", "identify", "transducer",
           "hysteresis"]
