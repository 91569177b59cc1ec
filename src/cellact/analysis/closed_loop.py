"""Closed loops on the nonlinear model: the servo with the stack's voltage limits, and a
phase-locked loop that drives the loaded actuator at resonance (Sec. V-B, V-C).

The servo runs about a bias voltage (default V_max/2: the stack only pushes one way), from
the nonlinear static equilibrium there; the controller acts on the error of the chosen
output from its value at that equilibrium, and the voltage is clipped to 0..V_max. A stack
with hysteresis (``[stack.hysteresis]``) puts its Prandtl–Ishlinskii operator and creep
between that voltage and the force source; with ``compensate`` the controller's command is
the desired effective voltage and the exact inverse operator maps it to the voltage
(``docs/hysteresis.md``, "In the servo loop").
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import control
import numpy as np
from numpy.typing import NDArray
from scipy.integrate import odeint

from cellact.analysis.frequency import frequency_response, interpolated_peak
from cellact.analysis.modes import analyze_modes
from cellact.analysis.servo import StepMetrics, _c_system, plant, plant_sign, step_metrics
from cellact.design.chain import Design
from cellact.design.compensator import Rational
from cellact.design.paths import with_values
from cellact.dynamics.chain import ChainModel
from cellact.dynamics.formulations import chain_model, linearize
from cellact.dynamics.hysteresis import StackTransducer, stack_transducer
from cellact.dynamics.linear import LinearModel
from cellact.errors import ModelError

__all__ = ["ServoRun", "servo_step", "TrackingError", "tracking_error", "reversal_approach",
           "ResonantDrive",
           "resonant_drive", "cycle_amplitudes", "CYCLES"]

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
    #: whether the stack's hysteresis was in the loop, and its inverse before the plant
    hysteresis: bool = False
    compensated: bool = False
    #: V_eff = y/β the force source saw (eq. H13), V; None without hysteresis
    effective_voltage: Array | None = None


@dataclass(frozen=True)
class TrackingError:
    """The error r − y of a closed-loop step after a time: RMS and largest (m), and the
    final error (m, the last sample)."""

    after_s: float
    rms: float
    max: float
    final: float


def tracking_error(run: ServoRun, after: float | None = None) -> TrackingError:
    """The tracking error of a step after ``after`` s (default: the linear model's settling
    time, when the loop without hysteresis is within 2 % of the step)."""
    if after is None:
        after = run.linear_step.settling_time_s if run.linear_step is not None else 0.0
        after = after if math.isfinite(after) else 0.0
    late = run.time >= after
    if not np.any(late):
        raise ModelError(f"tracking error after {after:g} s: the run ends at "
                         f"{run.time[-1]:g} s")
    e = run.reference - run.output[late]
    return TrackingError(float(after), float(np.sqrt(np.mean(e**2))),
                         float(np.max(np.abs(e))), float(e[-1]))


def reversal_approach(design: Design, reference: float, input: str = "force",
                      output: str = "output", bias_voltage: float | None = None) -> float:
    """The ``approach`` of :func:`servo_step` that makes a step of ``reference`` start on a
    reversal of the stack's voltage: V_max when the step raises the voltage (the stack came
    down to the bias), 0 V when it lowers it (the stack came up the loading curve)."""
    v_max = design.stack.max_voltage
    bias = v_max / 2 if bias_voltage is None else bias_voltage
    sign = plant_sign(plant(linearize(design, bias_voltage=bias), "voltage", output))
    return v_max if sign * reference > 0 else 0.0


def servo_step(design: Design, compensator: Rational | Sequence[Rational], reference: float,
               duration: float, sample_rate: float = 2000.0, input: str = "force",
               output: str = "output", bias_voltage: float | None = None,
               rtol: float = 1e-7, compensate: bool = False,
               approach: float | None = None) -> ServoRun:
    """A step of ``reference`` (m) in the output, closed through the nonlinear model.

    With the stack's hysteresis (``design.stack.hysteresis``) the voltage passes through
    its PI operator and creep (eqs. H2, H9, H13) before the force source, stepped inside the
    integration (:func:`_hysteretic_step`); ``compensate`` puts the exact inverse (eqs.
    H5-H7, with the creep's state subtracted) before the plant, so that the controller
    commands the effective voltage. ``approach`` is the voltage the stack came from to the
    bias, which sets the operators' memory: None, from the demagnetised state at 0 V along
    the initial loading curve (eq. H3); the stack's maximum, down the major loop's falling
    branch, so that a step raising the voltage starts on a reversal, where the slope of the
    loop is least (w_0). Without hysteresis ``compensate`` and ``approach`` change nothing.
    """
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
    transducer = stack_transducer(design.stack)
    t = np.linspace(0.0, duration, int(round(duration * sample_rate)) + 1)
    if transducer is not None:
        if approach is not None and not 0 <= approach <= v_max:
            raise ModelError(f"approach {approach:g} V: expected 0 V to {v_max:g} V")
        return _hysteretic_step(design, model, transducer, c_sys, lin_model, reference, t,
                                input, output, bias, rtol, compensate, c_lin, per_volt,
                                approach)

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
    return _run(t, reference, y, v, None, v_max, c_sys, lin_model, input, output, bias, False)


def _run(t: Array, reference: float, y: Array, v: Array, v_eff: Array | None, v_max: float,
         c_sys: control.StateSpace, lin_model: LinearModel, input: str, output: str,
         bias: float, compensated: bool) -> ServoRun:
    """The run's result beside the linear prediction (without hysteresis)."""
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
                    tuple(warnings), v_eff is not None, compensated, v_eff)


def _hysteretic_step(design: Design, model: ChainModel, tr: StackTransducer,
                     c_sys: control.StateSpace, lin_model: LinearModel, reference: float,
                     t: Array, input: str,
                     output: str, bias: float, rtol: float, compensate: bool,
                     c_lin: object, per_volt: float, approach: float | None) -> ServoRun:
    """The closed-loop step with the PI operator and creep in the loop (eqs. H2, H9, H13).

    The play operators' state z is stepped per accepted step of LSODA (scipy's
    ``solve_ivp`` stepper of the method ``odeint`` uses without hysteresis): within a step
    the right-hand side sees F_r = clip(z_n, v − r, v + r) with the memory z_n of the step's
    start, exact while v is monotone over the step, and continuous in the state, so that
    the error control sees a Lipschitz right-hand side; after the step z_{n+1} =
    clip(z_n, v_{n+1} − r, v_{n+1} + r), which leaves the right-hand side at the step's end
    unchanged (no jump in the method's history). Steps are at most the output's sample
    interval, so that the memory is updated at least once a sample and a reversal within a
    step (whose excursion the frozen memory misses) stays below the motion of one sample.
    The creep modes (eq. H9) are ODE states
    driven by the PI output. Starting state: the operators loaded from zero to the bias
    (eq. H3) or through ``approach`` to the bias, the creep at rest, the chain at the
    static equilibrium of V_eff(bias).
    With ``compensate`` the command is the effective voltage about V_eff(bias), and the
    voltage is the inverse operator's output, from the state matching z_n (eq. H7), at
    β × command − creep: V_eff then equals the command exactly while the voltage is within
    its limits, and the two memories stay matched after a saturation.
    """
    from scipy.integrate import LSODA

    op, beta = tr.operator, tr.beta
    inv = op.inverse() if compensate else None
    v_max = design.stack.max_voltage
    f_per_v = model.p.drive_sign * model.p.force_per_volt
    ac, bc, cc, dc = (np.asarray(x, dtype=float) for x in (c_sys.A, c_sys.B, c_sys.C, c_sys.D))
    nc = ac.shape[0]
    z_rest = op.initial_state(bias) if approach is None else \
        op.step(op.initial_state(approach), bias)
    y_rest = op.output(z_rest)
    v_eff0 = y_rest / beta
    creep = tr.creep(max(float(t[-1]), tr.creep_time)) if tr.creep_gamma else None
    taus = np.zeros(0) if creep is None else creep.taus
    gains = np.zeros(0) if creep is None else tr.creep_gamma * creep.gains
    n = model.ndof
    k = _index(model, output)
    x0 = _rest_state(model, f_per_v * v_eff0)
    y0 = x0[k]
    command0 = v_eff0 if compensate else bias
    memory = {"z": z_rest, "zi": op.inverse_state(z_rest)}

    def drive(s: Array) -> tuple[float, float, float]:
        """(voltage, PI output, creep) at a state, with the memory of the step's start."""
        e = reference - (s[k] - y0)
        xc = s[2 * n:2 * n + nc]
        u = float((cc @ xc)[0] + dc[0, 0] * e) if nc else float(dc[0, 0] * e)
        command = command0 + u * per_volt
        c = float(gains @ (s[2 * n + nc:] - y_rest)) if len(gains) else 0.0
        v = command if inv is None else inv.output(inv.step(memory["zi"], beta * command - c))
        v = min(max(v, 0.0), v_max)
        return v, op.output(op.step(memory["z"], v)), c

    def rhs(time: float, s: Array) -> Array:
        _, y_pi, c = drive(s)
        z, zd = s[:n], s[n:2 * n]
        extra = None if c_lin is None else c_lin @ zd  # type: ignore[operator]
        e = reference - (z[k] - y0)
        acc = model.accelerations(z, zd, f_per_v * (y_pi + c) / beta, extra)
        return np.concatenate((zd, acc, ac @ s[2 * n:2 * n + nc] + bc[:, 0] * e,
                               (y_pi - s[2 * n + nc:]) / taus))

    s0 = np.concatenate((x0, np.zeros(nc), np.full(len(taus), y_rest)))
    scale = max(abs(reference), 1e-9)
    atol = np.concatenate((np.full(n, rtol * scale), np.full(n, rtol * scale * 1e3),
                           np.full(nc, 1e-12), np.full(len(taus), rtol * scale)))
    solver = LSODA(rhs, 0.0, s0, float(t[-1]), rtol=rtol, atol=atol,
                   max_step=float(t[1] - t[0]) if len(t) > 1 else np.inf)
    states = np.empty((len(t), len(s0)))
    volts, v_eff = np.empty(len(t)), np.empty(len(t))
    states[0] = s0
    volts[0], y_pi, c = drive(s0)
    v_eff[0] = (y_pi + c) / beta
    done, steps = 1, 0
    while done < len(t):
        message = solver.step() if solver.status == "running" else "stopped early"
        steps += 1
        if solver.status == "failed" or message or steps > 2_000_000:
            raise ModelError(f"closed-loop simulation failed near t = {solver.t:.4g} s: "
                             f"{message or 'too many steps'}")
        end = done + int(np.searchsorted(t[done:], solver.t, side="right"))
        if end > done:
            dense = solver.dense_output()
            for i in range(done, end):
                states[i] = dense(t[i])
                volts[i], y_pi, c = drive(states[i])
                v_eff[i] = (y_pi + c) / beta
            done = end
        memory["z"] = op.step(memory["z"], drive(solver.y)[0])
        memory["zi"] = op.inverse_state(memory["z"])
    y = states[:, k] - y0
    return _run(t, reference, y, volts, v_eff, v_max, c_sys, lin_model, input, output, bias,
                compensate)


@dataclass(frozen=True)
class ResonantDrive:
    """Resonant drive by a phase-locked loop, beside a drive at a fixed frequency.

    Attributes
    ----------
    time, frequency_hz, output, fixed_output : ndarray, (nsamples,)
        The run: s, the PLL's drive frequency (Hz), the output (m, from its rest value)
        under the PLL and under the fixed frequency.
    fixed_frequency_hz : float
        The fixed drive: the first mode of the starting design.
    natural_frequency_hz : (float, float)
        The first mode before and after the wing mass changes.
    change_time : float
        When the wing mass changes, s.
    amplitude, fixed_amplitude : float
        The output's amplitude at the end of the run, PLL and fixed, m: a least-squares fit
        of a sinusoid in the drive phase over the last :data:`CYCLES` cycles (exact however
        few samples a cycle has).
    envelope_time, envelope : ndarray, (ngroups,)
        The PLL run's amplitude fitted over successive groups of :data:`CYCLES` cycles, at
        each group's mean time (s, m).
    settled : bool
        Whether the PLL's amplitude settled before the run ended (see
        :func:`resonant_drive`); if not, ``amplitude`` is still changing.
    linear_amplitude : float
        The steady amplitude the linear model predicts at the PLL's final frequency,
        A |H(j 2π f)| about the bias, m (an independent check of ``amplitude``).
    linear_peak_amplitude : float
        A times the peak of the linear model's |H| near the final first mode, m.
    """

    time: Array
    frequency_hz: Array
    output: Array
    fixed_output: Array
    fixed_frequency_hz: float
    natural_frequency_hz: tuple[float, float]
    change_time: float
    amplitude: float
    fixed_amplitude: float
    envelope_time: Array = field(default_factory=lambda: np.zeros(0))
    envelope: Array = field(default_factory=lambda: np.zeros(0))
    settled: bool = True
    linear_amplitude: float = math.nan
    linear_peak_amplitude: float = math.nan

    @property
    def amplification(self) -> float:
        """PLL amplitude over the fixed drive's, at the end of the run."""
        return self.amplitude / self.fixed_amplitude if self.fixed_amplitude > 0 else math.inf


#: Drive cycles per amplitude fit.
CYCLES = 4


def cycle_amplitudes(time: Array, phase: Array, y: Array,
                     cycles: int = CYCLES) -> tuple[Array, Array]:
    """(t, amplitude) of y fitted as a sin ψ + b cos ψ + c over successive groups of
    ``cycles`` whole cycles of the drive phase ψ (rad): the group's mean time and
    hypot(a, b). Least squares on the samples: exact for a steady sinusoid at any sampling
    rate with a few samples per cycle. Groups with fewer than 4 samples are dropped."""
    group = np.floor(phase / (2 * math.pi * cycles)).astype(np.int64)
    starts = np.flatnonzero(np.r_[True, group[1:] != group[:-1]])
    ends = np.r_[starts[1:], len(group)]
    whole = ends - starts >= 4
    if len(starts) > 2:  # the first and last groups are partial
        whole[0] = whole[-1] = False
    starts, ends = starts[whole], ends[whole]
    if not len(starts):
        return np.zeros(0), np.zeros(0)
    sn, cs = np.sin(phase), np.cos(phase)
    basis = np.stack((sn, cs, np.ones_like(sn)), axis=-1)              # (n, 3)
    terms = np.concatenate((basis[:, :, None] * basis[:, None, :],
                            (basis * y[:, None])[:, :, None]), axis=2)  # (n, 3, 4)
    total = np.concatenate((np.zeros((1, 3, 4)), np.cumsum(terms, axis=0)))
    sums = total[ends] - total[starts]                                  # (groups, 3, 4)
    coef = np.linalg.solve(sums[:, :, :3], sums[:, :, 3:])[..., 0]
    mid = 0.5 * (time[starts] + time[ends - 1])
    return mid, np.hypot(coef[:, 0], coef[:, 1])


def _settled(t_env: Array, env: Array, span: float, tolerance: float) -> bool:
    """Whether the envelope changed by less than ``tolerance`` (relative) over ``span`` s
    at the end."""
    if len(env) < 3 or t_env[-1] - t_env[0] < span:
        return False
    before = float(np.interp(t_env[-1] - span, t_env, env))
    return abs(env[-1] - before) <= tolerance * abs(env[-1])


def resonant_drive(design: Design, duration: float, amplitude_v: float, wing_mass: float | None,
                   output: str = "load_1", bias_voltage: float | None = None,
                   sample_rate: float = 2000.0, *, settle: bool = True,
                   tolerance: float = 0.01, max_duration: float | None = None,
                   progress: Callable[[float, float], None] | None = None) -> ResonantDrive:
    """Drive at the first mode with a PLL; change the wing mass half way (if given).

    The drive is V = V_bias + A sin ψ, ψ' = 2π f. The low-passed products of the output
    with sin ψ and -cos ψ are (Y/2)cos φ and (Y/2)sin φ for a lag φ; their angle,
    90° - φ, is zero at resonance and steers f (integral action). The loop is made slower
    than the resonator settles (gain ζ²ωf/2, filter ≥ 1/(2ζω)), and f is kept within a
    quarter and four times the first modes. The fixed-frequency run keeps the first mode of
    the starting design.

    With ``settle`` the run goes on past ``duration`` (up to ``max_duration``, default
    four times ``duration``) until the PLL's amplitude has settled: its cycle amplitude
    (:func:`cycle_amplitudes`) changed by less than ``tolerance`` over the last envelope
    time constant 1/(ζω) (at least 5 cycles); ``settled`` says whether it did. The
    result's ``linear_amplitude`` is the linear model's steady amplitude at the final
    frequency. ``progress(done_s, planned_s)`` is called after each piece of the run.
    """
    v_max = design.stack.max_voltage
    bias = v_max / 2 if bias_voltage is None else bias_voltage
    if amplitude_v <= 0 or bias - amplitude_v < 0 or bias + amplitude_v > v_max:
        raise ModelError(f"--amplitude {amplitude_v:g} V about {bias:g} V leaves 0..{v_max:g} V")
    if not duration > 0 or not math.isfinite(duration):
        raise ModelError(f"--duration {duration:g} s: expected a positive time")
    if not 0 < tolerance < 1:
        raise ModelError(f"tolerance {tolerance:g}: expected a fraction between 0 and 1")
    limit = 4 * duration if max_duration is None else max(max_duration, duration)
    before = design
    after = before if wing_mass is None else with_values(before, {"load.wing_mass": wing_mass})
    linear = [linearize(d, bias_voltage=bias) for d in (before, after)]
    f1 = [float(analyze_modes(m).natural_frequencies_hz[0]) for m in linear]
    models = [chain_model(d) for d in (before, after)]
    sign = plant_sign(plant(linear[0], "voltage", output))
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
    dt = 1.0 / sample_rate
    piece = max(20.0 / f1[0], 2.0)          # s of run between progress calls and checks
    span = max(5.0 / f1[1], 1.0 / (zeta * 2 * math.pi * f1[1]))
    states = {pll: np.concatenate((x0, [0.0, f1[0], 0.0, 0.0])) for pll in (True, False)}
    runs: dict[bool, list[Array]] = {True: [states[True][None]], False: [states[False][None]]}
    times = [np.zeros(1)]
    t_now, samples, settled = 0.0, 0, False
    while True:
        end = t_now + piece if t_now + piece < duration else (
            duration if t_now < duration - 0.5 * dt else min(t_now + piece, limit))
        if t_now < change < end:
            end = change
        count = int(round(end * sample_rate)) - samples
        if count < 1:
            break
        grid = (samples + np.arange(count + 1)) / sample_rate
        grid[0] = t_now
        seg = 1 if t_now >= change - 0.5 * dt else 0
        for pll in (True, False):
            sol = odeint(make(models[seg], dampers[seg], pll), states[pll], grid, tfirst=True,
                         rtol=1e-7, atol=1e-11, mxstep=200000)
            states[pll] = sol[-1]
            runs[pll].append(sol[1:])
        times.append(grid[1:])
        samples += count
        t_now = float(grid[-1])
        done = False
        if t_now >= duration - 0.5 * dt:
            run = np.vstack(runs[True])
            t_all = np.concatenate(times)
            t_env, env = cycle_amplitudes(t_all, run[:, 2 * n], run[:, k] - y0)
            after_change = t_env > (change if wing_mass is not None else 0.0)
            settled = bool(_settled(t_env[after_change], env[after_change], span, tolerance))
            done = not settle or settled or t_now >= limit - 0.5 * dt
        if progress is not None:
            progress(t_now, t_now if done else duration if t_now < duration - 0.5 * dt
                     else limit)
        if done:
            break
    t = np.concatenate(times)
    pll_run, fixed_run = np.vstack(runs[True]), np.vstack(runs[False])
    out_pll = pll_run[:, k] - y0
    out_fixed = fixed_run[:, k] - y0
    t_env, env = cycle_amplitudes(t, pll_run[:, 2 * n], out_pll)
    _, env_fixed = cycle_amplitudes(t, fixed_run[:, 2 * n], out_fixed)
    f_end = float(pll_run[-1, 2 * n + 1])
    fr = frequency_response(linear[1], np.array([f_end]), "voltage", output, markers=False)
    band = np.geomspace(0.8 * f1[1], 1.25 * f1[1], 801)
    peak = frequency_response(linear[1], band, "voltage", output, markers=False)
    _, h_peak = interpolated_peak(band, peak.response[0], near_hz=f1[1])
    return ResonantDrive(
        time=t, frequency_hz=pll_run[:, 2 * n + 1], output=out_pll, fixed_output=out_fixed,
        fixed_frequency_hz=f1[0], natural_frequency_hz=(f1[0], f1[1]), change_time=change,
        amplitude=float(env[-1]) if len(env) else math.nan,
        fixed_amplitude=float(env_fixed[-1]) if len(env_fixed) else math.nan,
        envelope_time=t_env, envelope=env, settled=settled,
        linear_amplitude=amplitude_v * float(abs(fr.response[0, 0])),
        linear_peak_amplitude=amplitude_v * h_peak,
    )
