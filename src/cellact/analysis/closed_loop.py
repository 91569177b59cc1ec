"""Closed loops on the nonlinear model: the servo with the stack's voltage limits, and a
phase-locked loop that drives the loaded actuator at resonance (Sec. V-B, V-C).

The servo runs about a bias voltage (default V_max/2: the stack only pushes one way), from
the nonlinear static equilibrium there; the controller acts on the error of the chosen
output from its value at that equilibrium, and the voltage is clipped to 0..V_max.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import control
import numpy as np
from numpy.typing import NDArray
from scipy.integrate import odeint

from cellact.analysis.modes import analyze_modes
from cellact.analysis.servo import StepMetrics, _c_system, plant, plant_sign, step_metrics
from cellact.design.chain import Design
from cellact.design.compensator import Rational
from cellact.design.paths import with_values
from cellact.dynamics.chain import ChainModel
from cellact.dynamics.formulations import chain_model, linearize
from cellact.errors import ModelError

__all__ = ["ServoRun", "servo_step", "ResonantDrive", "resonant_drive"]

Array = NDArray[np.float64]


def _index(model: ChainModel, output: str) -> int:
    if output == "output":
        return 2 * model.n - 2
    if output.startswith("load_") and output[5:].isdigit() and 1 <= int(output[5:]) <= model.extra:
        return 2 * model.n + int(output[5:]) - 1
    raise ModelError(f"output {output!r}: the closed loops measure output or load_J")


def _rest_state(model: ChainModel, f0: float) -> Array:
    q = model.equilibrium(f0)
    z = model.junctions(q)
    if model.load is not None:
        z[2 * model.n:] = model.load.lever * z[2 * model.n - 2]  # chain springs unstretched
    return np.concatenate((z, np.zeros(model.ndof)))


def _damping(design: Design, model: ChainModel):  # noqa: ANN202
    lin = linearize(design)
    if design.damping.model in ("viscous", "none"):
        return None
    return (lin.damping - model.load_damping()).tocsr()


@dataclass(frozen=True)
class ServoRun:
    """A closed-loop step on the nonlinear model beside the linear prediction."""

    time: Array
    reference: float
    output: Array
    linear_output: Array
    voltage: Array
    saturated_fraction: float
    step: StepMetrics | None
    linear_step: StepMetrics | None
    bias_voltage: float
    warnings: tuple[str, ...]


def servo_step(design: Design, compensator: Rational | Sequence[Rational], reference: float,
               duration: float, sample_rate: float = 2000.0, input: str = "force",
               output: str = "output", bias_voltage: float | None = None,
               rtol: float = 1e-7) -> ServoRun:
    """A step of ``reference`` (m) in the output, closed through the nonlinear model."""
    model = chain_model(design)
    v_max = design.stack.max_voltage
    bias = v_max / 2 if bias_voltage is None else bias_voltage
    if not 0 <= bias <= v_max:
        raise ModelError(f"--bias {bias:g} V: expected 0 V to {v_max:g} V")
    f_per_v = model.p.drive_sign * model.p.force_per_volt
    factors = [compensator] if isinstance(compensator, Rational) else list(compensator)
    lin_model = linearize(design, bias_voltage=bias)
    sign = plant_sign(plant(lin_model, input, output))
    c_sys = sign * _c_system(factors)
    ac, bc, cc, dc = (np.asarray(x, dtype=float) for x in (c_sys.A, c_sys.B, c_sys.C, c_sys.D))
    x0 = _rest_state(model, f_per_v * bias)
    k = _index(model, output)
    y0 = x0[k]
    n = model.ndof
    c_lin = _damping(design, model)
    per_volt = 1.0 if input == "voltage" else 1.0 / f_per_v

    def volts(x: Array, xc: Array) -> float:
        e = reference - (x[k] - y0)
        u = float((cc @ xc)[0] + dc[0, 0] * e) if cc.size else float(dc[0, 0] * e)
        return min(max(bias + u * per_volt, 0.0), v_max)

    def rhs(t: float, s: Array) -> Array:
        x, xc = s[:2 * n], s[2 * n:]
        v = volts(x, xc)
        z, zd = x[:n], x[n:]
        extra = None if c_lin is None else c_lin @ zd
        e = reference - (z[k] - y0)
        return np.concatenate((zd, model.accelerations(z, zd, f_per_v * v, extra),
                               ac @ xc + bc[:, 0] * e))

    t = np.linspace(0.0, duration, int(round(duration * sample_rate)) + 1)
    s0 = np.concatenate((x0, np.zeros(ac.shape[0])))
    scale = max(abs(reference), 1e-9)
    atol = np.concatenate((np.full(n, rtol * scale), np.full(n, rtol * scale * 1e3),
                           np.full(ac.shape[0], 1e-12)))
    sol, info = odeint(rhs, s0, t, tfirst=True, rtol=rtol, atol=atol, mxstep=200000,
                       full_output=True)
    if info["message"] != "Integration successful.":
        raise ModelError(f"closed-loop simulation failed: {info['message']}")
    y = sol[:, k] - y0
    v = np.array([volts(s[:2 * n], s[2 * n:]) for s in sol])
    saturated = float(np.mean((v <= 0.0) | (v >= v_max)))
    closed = control.feedback(control.series(c_sys, plant(lin_model, input, output)), 1)
    y_lin = reference * np.asarray(control.step_response(closed, T=t).outputs).ravel()
    warnings = []
    if saturated > 0:
        warnings.append(f"the drive saturated at 0 V or {v_max:g} V for {saturated:.1%} of the "
                        "run: the linear step metrics do not hold")

    def metrics(series: Array) -> StepMetrics | None:
        try:
            return step_metrics(t, series / reference)
        except ModelError:
            return None

    return ServoRun(t, reference, y, y_lin, v, saturated, metrics(y), metrics(y_lin), bias,
                    tuple(warnings))


@dataclass(frozen=True)
class ResonantDrive:
    """Resonant drive by a phase-locked loop, beside a drive at a fixed frequency."""

    time: Array
    frequency_hz: Array
    output: Array
    fixed_output: Array
    fixed_frequency_hz: float
    natural_frequency_hz: tuple[float, float]
    change_time: float
    amplitude: float
    fixed_amplitude: float


def resonant_drive(design: Design, duration: float, amplitude_v: float, wing_mass: float | None,
                   output: str = "load_1", bias_voltage: float | None = None,
                   sample_rate: float = 2000.0) -> ResonantDrive:
    """Drive at the first mode with a PLL; change the wing mass half way (if given).

    The drive is V = V_bias + A sin ψ, ψ' = 2π f. The low-passed products of the output
    with sin ψ and -cos ψ are (Y/2)cos φ and (Y/2)sin φ for a lag φ; their angle,
    90° - φ, is zero at resonance and steers f (integral action). The loop is made slower
    than the resonator settles (gain ζ²ωf/2, filter ≥ 1/(2ζω)), and f is kept within a
    quarter and four times the first modes. The fixed-frequency run keeps the first mode of
    the starting design.
    """
    v_max = design.stack.max_voltage
    bias = v_max / 2 if bias_voltage is None else bias_voltage
    if amplitude_v <= 0 or bias - amplitude_v < 0 or bias + amplitude_v > v_max:
        raise ModelError(f"--amplitude {amplitude_v:g} V about {bias:g} V leaves 0..{v_max:g} V")
    before = design
    after = before if wing_mass is None else with_values(before, {"load.wing_mass": wing_mass})
    f1 = [float(analyze_modes(linearize(d, bias_voltage=bias)).natural_frequencies_hz[0])
          for d in (before, after)]
    models = [chain_model(d) for d in (before, after)]
    sign = plant_sign(plant(linearize(before, bias_voltage=bias), "voltage", output))
    f_per_v = models[0].p.drive_sign * models[0].p.force_per_volt
    n = models[0].ndof
    k = _index(models[0], output)
    x0 = _rest_state(models[0], f_per_v * bias)
    y0 = x0[k]
    zeta = design.damping.ratio if design.damping.model == "modal" else 0.02
    zeta = max(zeta, 0.005)
    # the loop must be slower than the resonator settles (1/(ζω)): gain ~ ζ² ω f / 2
    tau = max(3.0 / f1[0], 0.5 / (zeta * 2 * math.pi * f1[0]))
    gain = 0.5 * zeta**2 * 2 * math.pi * f1[0] ** 2  # Hz/s per radian of phase error
    f_lo, f_hi = 0.25 * min(f1), 4.0 * max(f1)
    dampers = [_damping(d, m) for d, m in zip((before, after), models, strict=True)]

    def make(model: ChainModel, c_lin, pll: bool):  # noqa: ANN001, ANN202
        def rhs(t: float, s: Array) -> Array:
            z, zd = s[:n], s[n:2 * n]
            psi, f, quad, amp = s[2 * n:2 * n + 4]
            v = bias + amplitude_v * math.sin(psi)
            y = sign * (z[k] - y0)
            extra = None if c_lin is None else c_lin @ zd
            acc = model.accelerations(z, zd, f_per_v * v, extra)
            dquad = (y * math.sin(psi) - quad) / tau
            damp = (-y * math.cos(psi) - amp) / tau
            error = math.atan2(quad, amp)  # 90 deg - phase lag: zero at resonance
            df = gain * error if pll and t > 2 * tau and f_lo < f < f_hi else 0.0
            return np.concatenate((zd, acc, [2 * math.pi * f, df, dquad, damp]))
        return rhs

    change = duration / 2 if wing_mass is not None else duration
    t = np.linspace(0.0, duration, int(round(duration * sample_rate)) + 1)
    runs = {}
    for pll in (True, False):
        state = np.concatenate((x0, [0.0, f1[0], 0.0, 0.0]))
        pieces: list[Array] = []
        for seg, (lo, hi) in enumerate(((0.0, change), (change, duration))):
            times = t[(t >= lo) & (t <= hi)]
            if len(times) < 2:
                continue
            if seg == 1 and pieces:
                times = np.concatenate(([lo], times[times > lo]))
            sol = odeint(make(models[seg], dampers[seg], pll), state, times, tfirst=True,
                         rtol=1e-7, atol=1e-11, mxstep=200000)
            state = sol[-1]
            pieces.append(sol if not pieces else sol[1:])
        runs[pll] = np.vstack(pieces)
    out_pll = runs[True][:, k] - y0
    out_fixed = runs[False][:, k] - y0
    tail = t > duration - min(0.2 * duration, 20 / f1[1])
    return ResonantDrive(
        time=t, frequency_hz=runs[True][:, 2 * n + 1], output=out_pll, fixed_output=out_fixed,
        fixed_frequency_hz=f1[0], natural_frequency_hz=(f1[0], f1[1]), change_time=change,
        amplitude=float(0.5 * np.ptp(out_pll[tail])),
        fixed_amplitude=float(0.5 * np.ptp(out_fixed[tail])),
    )
