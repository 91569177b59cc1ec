r"""Time simulation of the nonlinear equations of motion, beside the linear model.

The nonlinear model is :meth:`cellact.dynamics.chain.ChainModel.accelerations` (exact
trigonometry, any φ up to the links standing square), integrated in junction
coordinates with the explicit DOP853 (:func:`_integrate` says why). The linear model is
the derived formulation linearised at rest, integrated the same way, so that the two
differ only by the nonlinearity. Damping: ``viscous`` dashpots act inside the nonlinear
model; Rayleigh's sparse αM + βK and the low-rank modal term of the rest linearisation
(:class:`~cellact.dynamics.damping.ModalDamping`, the modes up to 3x the signal's
fastest frequency) act on ż in both as forces, O(N) (O(NK)) per right-hand side.

A stack with hysteresis (``[stack.hysteresis]``) drives both models with the effective
voltage V_eff = (PI[V] + creep)/β (``docs/hysteresis.md``, eqs. H2, H9, H13), computed
beforehand on a grid at least as fine as the output's and 64 points per period of the
signal's fastest frequency, and interpolated linearly in the right-hand side. That is
exact at the grid's points because the PI operator is rate-independent: its output at a
sample depends only on the input's values at the samples before (the order, not the
timing), so the input needs no finer sampling than its turning points; a turning point
between two samples is missed by at most 1 − cos(π/64) = 0.12 % of a sine's amplitude.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sps
from numpy.typing import NDArray
from scipy.integrate import solve_ivp
from scipy.linalg import cho_solve_banded, cholesky_banded
from scipy.sparse.linalg import spsolve

from cellact.analysis.modes import modal_damping_note, with_modal_damping
from cellact.analysis.signals import Signal
from cellact.design.chain import Design
from cellact.dynamics.chain import ChainModel
from cellact.dynamics.formulations import chain_model, linearize, sparse_to_banded
from cellact.dynamics.hysteresis import stack_transducer
from cellact.errors import ModelError

__all__ = ["Simulation", "simulate", "energy"]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class Simulation:
    """Sampled responses.

    Attributes
    ----------
    time, voltage : ndarray, (nsamples,)
    nonlinear, linear : dict of name -> ndarray (nsamples,)
        Outputs (``output`` is Δr4 at the top, m; ``phi_I`` rad; ``y_pI`` m;
        ``stroke_I`` m). ``linear`` is empty when not asked for.
    states : ndarray, (nsamples, 4N)
        Nonlinear state [z, ż] in junction coordinates.
    effective_voltage : ndarray, (nsamples,), optional
        V_eff = y/β the force source saw, V, when the stack has hysteresis (eq. H13).
    """

    time: Array
    voltage: Array
    nonlinear: dict[str, Array]
    linear: dict[str, Array]
    states: Array
    signal: str
    units: int
    attrs: dict[str, object] = field(default_factory=dict)
    warnings: tuple[str, ...] = ()
    effective_voltage: Array | None = None

    def to_dataset(self):  # noqa: ANN201
        """The simulation as an ``xarray.Dataset`` with units in the attributes."""
        import xarray as xr

        data = {"voltage": ("time", self.voltage, {"units": "V"})}
        if self.effective_voltage is not None:
            data["effective_voltage"] = ("time", self.effective_voltage,
                                         {"units": "V", "model": "hysteresis and creep"})
        for label, series in (("nonlinear", self.nonlinear), ("linear", self.linear)):
            for name, values in series.items():
                unit = "rad" if name.startswith("phi") else "m"
                data[f"{name}_{label}"] = ("time", values, {"units": unit,
                                                            "model": label})
        return xr.Dataset(data, coords={"time": ("time", self.time, {"units": "s"})},
                          attrs={k: str(v) for k, v in self.attrs.items()})


def _outputs(model: ChainModel, z: Array, names: Sequence[str]) -> dict[str, Array]:
    """Output time series from junction states z, (nsamples, 2N), exactly."""
    out: dict[str, Array] = {}
    n2 = 2 * model.n
    tops = z[:, 0:n2:2]
    bases = np.hstack([np.zeros((len(z), 1)), tops[:, :-1]])
    for name in names:
        if name == "output":
            out[name] = tops[:, -1].copy()
        elif name == "load":
            out[name] = (1.0 if model.load is None else model.load.lever) * tops[:, -1]
        elif name.startswith("load_"):
            out[name] = z[:, n2 + int(name[5:]) - 1].copy()
        else:
            kind, index = _split(name, model.n)
            if kind == "stroke":
                out[name] = tops[:, index] - bases[:, index]
            elif kind == "y_p":
                out[name] = z[:, 2 * index + 1].copy()
            else:
                arg = math.sin(model.p.theta0) + (tops[:, index] - bases[:, index]) / (
                    2 * model.p.l1)
                out[name] = np.arcsin(arg) - model.p.theta0
    return out


def _check_output(name: str, model: ChainModel) -> None:
    if name in ("output", "load") and (name == "output" or model.load is not None):
        return
    if name.startswith("load_") and name[5:].isdigit() and 1 <= int(name[5:]) <= model.extra:
        return
    _split(name, model.n)


def _split(name: str, units: int) -> tuple[str, int]:
    for kind in ("phi_", "y_p", "stroke_"):
        if name.startswith(kind) and name[len(kind):].isdigit():
            index = int(name[len(kind):])
            if 1 <= index <= units:
                return kind.rstrip("_"), index - 1
    raise ModelError(f"output {name!r}: expected output, phi_I, y_pI or stroke_I with I from "
                     f"1 to {units}")


def energy(model: ChainModel, state: Array) -> float:
    """T + V of a junction state [z, ż] (no sources), the load's included, J."""
    n = model.ndof
    z, zd = state[:n], state[n:]
    q = model.from_junctions(z)
    qd = model.junction_map(q) @ zd
    return (model.kinetic_energy(q, qd) + model.potential_energy(q)
            + model.load_energy(z, zd))


def simulate(design: Design, signal: Signal, duration: float, sample_rate: float,
             outputs: Sequence[str] = ("output",), linear: bool = True,
             initial_state: Array | None = None, rtol: float = 1e-7,
             progress: Callable[[float], None] | None = None) -> Simulation:
    """Simulate the nonlinear (and linear) response to a voltage signal.

    Parameters
    ----------
    design : Design
    signal : Signal
        The drive voltage.
    duration, sample_rate : float
        Length (s) and output sample rate (Hz).
    outputs : sequence of str
        Outputs to record.
    linear : bool
        Also simulate the linear model (rest linearisation).
    initial_state : ndarray, optional
        [z, ż] at t = 0 (default: rest).
    rtol : float
        Relative tolerance of the integrator.
    progress : callable, optional
        Called with the fraction done after each chunk of the run.
    """
    if duration <= 0 or sample_rate <= 0:
        raise ModelError(f"duration {duration:g} s and sample rate {sample_rate:g} Hz: "
                         "expected positive values")
    model = chain_model(design)
    for name in outputs:
        _check_output(name, model)
    n = model.ndof
    f_per_v = model.p.drive_sign * model.p.force_per_volt
    samples = int(round(duration * sample_rate)) + 1
    t = np.linspace(0.0, duration, samples)
    volts = signal.voltage(t)
    fastest = max(signal.max_frequency, 100.0)
    drive = _drive(design, signal, t, duration)
    hmax = 0.5 / fastest
    lin = with_modal_damping(linearize(design), fastest)
    modal = lin.modal_damping
    # the nonlinear model has the viscous and the load's dampers inside; add the rest:
    # Rayleigh's sparse αM + βK, and the modal term as a low-rank force (O(N K))
    c_extra = (lin.sparse_damping - model.load_damping()).tocsr() \
        if design.damping.model == "rayleigh" else None

    def damping_force(zd: Array, sparse: sps.csr_matrix | None) -> Array | None:
        force = None if sparse is None else sparse @ zd
        if modal is not None and modal.count:
            force = modal.force(zd) if force is None else force + modal.force(zd)
        return force

    def rhs_nonlinear(time: float, x: Array) -> Array:
        f0 = f_per_v * drive(time)
        zd = x[n:]
        return np.concatenate((zd, model.accelerations(x[:n], zd, f0,
                                                       damping_force(zd, c_extra))))

    x0 = np.zeros(2 * n) if initial_state is None else np.asarray(initial_state, float)
    # absolute tolerances scaled to the motion: the static stroke at the largest voltage
    static = abs(float(lin.output_vector("output") @ spsolve(lin.stiffness.tocsc(),
                                                             lin.force_input)))
    v_eff = np.array([drive(time) for time in t]) if design.stack.hysteresis else None
    peak = float(np.max(np.abs(volts if v_eff is None else np.r_[volts, v_eff])))
    x_scale = max(static * abs(f_per_v) * peak, 1e-9)
    if initial_state is not None:
        x_scale = max(x_scale, float(np.max(np.abs(initial_state[:n]))))
    atol_x = rtol * x_scale
    atol = np.concatenate((np.full(n, atol_x), np.full(n, atol_x * 2 * math.pi * fastest)))
    states = _integrate(rhs_nonlinear, x0, t, rtol, atol, hmax, progress, 0.5 if linear else 1)
    result_lin: dict[str, Array] = {}
    if linear:
        mass_upper = cholesky_banded(sparse_to_banded(lin.mass), lower=False)
        k_lin = lin.stiffness.tocsr()
        c_sparse = lin.sparse_damping.tocsr()
        b = lin.force_input

        def rhs_linear(time: float, x: Array) -> Array:
            f0 = f_per_v * drive(time)
            z, zd = x[:n], x[n:]
            force = b * f0 - k_lin @ z - damping_force(zd, c_sparse)
            return np.concatenate((zd, cho_solve_banded((mass_upper, False), force,
                                                        check_finite=False)))

        done = (lambda f: progress(0.5 + 0.5 * f)) if progress else None
        lin_states = _integrate(rhs_linear, x0, t, rtol, atol, hmax, done, 1)
        result_lin = _outputs(model, lin_states[:, :n], outputs)
    note = modal_damping_note(lin, fastest)
    return Simulation(
        warnings=_warnings(design, model, t, states[:, :n]) + ((note,) if note else ()),
        time=t, voltage=volts, nonlinear=_outputs(model, states[:, :n], outputs),
        linear=result_lin, states=states, signal=signal.description, units=model.n,
        attrs={"signal": signal.description, "damping": design.damping.model,
               "design": design.name, "units": model.n,
               **({"hysteresis": "Prandtl-Ishlinskii with creep (docs/hysteresis.md)"}
                  if v_eff is not None else {})},
        effective_voltage=v_eff,
    )


#: Grid points per period of the signal's fastest frequency for V_eff (module docstring).
HYSTERESIS_POINTS_PER_PERIOD = 64


def _drive(design: Design, signal: Signal, t: Array, duration: float) -> Callable[[float], float]:
    """The voltage the force source sees at a time: V, or V_eff with hysteresis (eq. H13)
    interpolated on its grid (module docstring)."""
    transducer = stack_transducer(design.stack)
    if transducer is None:
        return lambda time: float(signal.voltage(time))
    count = max(len(t), int(math.ceil(duration * HYSTERESIS_POINTS_PER_PERIOD
                                      * signal.max_frequency)) + 1)
    grid = np.linspace(0.0, duration, count)
    v_eff = transducer.effective_voltage(grid, np.asarray(signal.voltage(grid), dtype=float))
    return lambda time: float(np.interp(time, grid, v_eff))


def _warnings(design: Design, model: ChainModel, t: Array, z: Array) -> tuple[str, ...]:
    """What the nonlinear run did that the real actuator would not survive."""
    tops = z[:, 0:2 * model.n:2]
    d = tops - np.hstack([np.zeros((len(z), 1)), tops[:, :-1]])
    sin_t = math.sin(model.p.theta0) + d / (2 * model.p.l1)
    out = []
    if np.min(sin_t) < 0:
        k, unit = np.unravel_index(np.argmax(sin_t < 0), sin_t.shape)
        out.append(f"unit {unit + 1} passed flat (theta < 0) at t = {t[k]:.4g} s: the rhombus "
                   "snapped through, which the real flexures would not survive (too little "
                   "damping or too strong a drive)")
    rotation = float(np.max(np.abs(np.arcsin(np.clip(sin_t, -1, 1)) - model.p.theta0)))
    outer = design.outermost
    corner = getattr(outer, "corner_flexure", None)
    for where, hinge in (("apex", getattr(outer, "apex_hinge", None)), ("corner", corner)):
        if hinge is not None and hinge.yield_strength is not None:
            stress = hinge.bending_stress(rotation)
            if stress > hinge.yield_strength:
                out.append(f"the {where} flexures turn up to {math.degrees(rotation):.3g} deg, "
                           f"a bending stress of {stress / 1e6:.4g} MPa, over their yield "
                           f"strength of {hinge.yield_strength / 1e6:.4g} MPa")
    return tuple(dict.fromkeys(out))


def _integrate(rhs: Callable[[float, Array], Array], x0: Array, t: Array, rtol: float,
               atol: Array, hmax: float, progress: Callable[[float], None] | None,
               share: float) -> Array:
    """x(t) by the explicit Runge-Kutta method DOP853 (``docs/dynamics.md``, "Time
    simulation").

    The chain's spectrum is bounded whatever N (every mode lies in two bands of fixed
    edges, below about 300 Hz for the prototype), so the equations are not stiff: an
    explicit method needs no Jacobian, its memory is O(N), and its step, bounded by
    ``hmax`` and by the fastest mode, does not shrink with N; each step is 12 right-hand
    sides of O(N). LSODA (``odeint``), used before, may switch to BDF and difference a
    dense 4N x 4N Jacobian: O(N²) memory and O(N³) per factorisation.
    """
    chunks = np.array_split(np.arange(len(t)), min(20, max(1, len(t) // 200)))
    out = np.empty((len(t), len(x0)))
    out[0] = x0
    state = x0
    for i, idx in enumerate(chunks):
        times = t[max(idx[0] - 1, 0): idx[-1] + 1]
        if len(times) < 2:
            continue
        sol = solve_ivp(rhs, (times[0], times[-1]), state, method="DOP853", t_eval=times,
                        rtol=rtol, atol=atol, max_step=hmax)
        if not sol.success:
            raise ModelError(f"time integration failed near t = {sol.t[-1]:.4g} s: "
                             f"{sol.message}")
        out[max(idx[0] - 1, 0): idx[-1] + 1] = sol.y.T
        state = sol.y[:, -1]
        if progress:
            progress(share * (i + 1) / len(chunks))
    return out
