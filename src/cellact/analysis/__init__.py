"""Analyses: each takes models and returns results; none reads files or prints.

Submodules (imported where used, so that ``import cellact.analysis`` is cheap):

- ``modes``: natural modes, effective masses and transmission zeros of a linear model;
- ``frequency``: frequency responses of one model or a batch of them;
- ``simulate``: time simulation of the nonlinear equations beside the linear model;
- ``signals``: drive voltages for simulation (step, sine, chirp, sampled);
- ``excitation``: drive levels that keep the actuator in its linear range, at its damping;
- ``design_space``: the batched engine, statics and frequencies of many designs at once;
- ``sweep``: one to four design values varied over a grid;
- ``sample``: manufacturing tolerances through the model, with Sobol' indices;
- ``tune``: the free design values that put modes at target frequencies;
- ``servo``: loop analysis, step metrics and loop-shaping design;
- ``closed_loop``: the servo and the resonant drive on the nonlinear model;
- ``fit``: the physical model fitted to a measured frequency response;
- ``modal_fit``: a modal fit of a measured FRF, independent of the physical model;
- ``stabilization``: poles of a measured FRF by LSCF, and the stabilization diagram;
- ``record_checks``: whether a measured record can be fitted by the linear model;
- ``static_fit``: design values that reproduce a measured stroke and blocked force;
- ``impedance``: the electrical admittance of the actuator, its resonances and couplings;
- ``power``: amplifier power, power into the load, efficiency and power density;
- ``hysteresis_fit``: a Prandtl–Ishlinskii hysteresis fitted to a measured loop;
- ``budget``: the memory and time a run would take, from its sizes, before it runs;
- ``paper_check``: what the paper's printed frequencies would require of a model;
- ``wing_mass``: the resonance-tuning study with the wing mass changed.
"""

__all__ = ["modes", "frequency", "simulate", "signals", "excitation", "design_space", "sweep",
           "sample", "tune", "servo", "closed_loop", "fit", "modal_fit", "stabilization",
           "record_checks", "static_fit", "impedance", "power", "hysteresis_fit", "paper_check",
           "wing_mass", "budget"]
