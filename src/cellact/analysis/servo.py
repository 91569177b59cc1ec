"""Servo control of the output (Sec. V-C): loop analysis, step metrics, loop-shaping design.

The plant is the linear model's ``output/input`` (for the flapping wing: ``load_1`` over
``force`` f0, the paper's Y_p/F0). Margins are found at *every* crossover of the loop
L = C P on a dense logarithmic grid, each refined by root finding: lightly damped loops
cross more than once. Stability is decided by the closed-loop poles, not by the margins.

Definitions (also written in the output):

- gain margin at a phase crossover (∠L = -180° mod 360°): -20 log10 |L|, dB;
- phase margin at a gain crossover (|L| = 1): 180° + ∠L, wrapped into (-180°, 180°];
- rise time: from 10 % to 90 % of the final value of the unit-step response;
- settling time: the last time the response is outside ±2 % of its final value;
- overshoot: (peak - final) / final; steady-state error: 1 - final (unit reference).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import control
import numpy as np
from numpy.typing import NDArray
from scipy.optimize import brentq

from cellact.analysis.modes import analyze_modes
from cellact.design.compensator import Rational
from cellact.dynamics.linear import LinearModel
from cellact.errors import ModelError
from cellact.units import format_number

__all__ = ["StepMetrics", "LoopAnalysis", "plant", "plant_sign", "analyze_loop", "loop_response",
           "step_metrics",
           "design_compensator", "expand", "DEFINITIONS", "FactoredCompensator",
           "factor_compensator", "format_compensator"]

DEFINITIONS = {
    "gain_margin": "-20 log10 |L| at each phase crossover (angle of L = -180 deg mod 360), dB",
    "phase_margin": "180 deg + angle of L at each gain crossover (|L| = 1), wrapped to "
                    "(-180, 180] deg",
    "rise_time": "10 % to 90 % of the final value of the unit-step response, s",
    "settling_time": "last time outside +-2 % of the final value, s",
    "overshoot": "(peak - final) / final",
    "steady_state_error": "1 - final value, for a unit reference",
    "stable": "all closed-loop poles in the left half plane",
}


@dataclass(frozen=True)
class StepMetrics:
    """Unit-step response metrics of the closed loop (see :data:`DEFINITIONS`)."""

    rise_time_s: float
    settling_time_s: float
    overshoot: float
    steady_state_error: float
    peak: float
    final_value: float


@dataclass(frozen=True)
class LoopAnalysis:
    """Margins at every crossover, closed-loop stability and step metrics.

    ``sign`` is the sign the compensator was applied with: that of the plant's static
    gain, so that the loop is negative feedback (a plant whose output falls as its input
    rises needs a compensator of negative gain).
    """

    compensator: Rational
    input: str
    output: str
    sign: int
    stable: bool
    closed_loop_poles: NDArray[np.complex128]
    gain_margins_db: tuple[float, ...]
    phase_crossover_hz: tuple[float, ...]
    phase_margins_deg: tuple[float, ...]
    crossover_hz: tuple[float, ...]
    step: StepMetrics | None
    time: NDArray[np.float64] = field(default_factory=lambda: np.zeros(0))
    response: NDArray[np.float64] = field(default_factory=lambda: np.zeros(0))

    @property
    def min_gain_margin_db(self) -> float:
        """The smallest gain margin (inf when the phase never crosses -180°)."""
        return min(self.gain_margins_db, default=math.inf)

    @property
    def min_phase_margin_deg(self) -> float:
        """The smallest phase margin (inf when |L| never crosses 1)."""
        return min(self.phase_margins_deg, default=math.inf)


def plant(model: LinearModel, input: str, output: str) -> control.StateSpace:
    """P(s) = output/input of the linear model as a ``control.StateSpace``."""
    return model.to_control((input,), (output,))


def plant_sign(p: control.StateSpace) -> int:
    """+1 or -1: the sign of the plant's static gain."""
    return 1 if float(np.real(control.dcgain(p))) >= 0 else -1


Factors = Sequence[Rational]


def _as_factors(compensator: Rational | Factors) -> list[Rational]:
    return [compensator] if isinstance(compensator, Rational) else list(compensator)


def _c_of(factors: list[Rational], s: NDArray[Any]) -> NDArray[Any]:
    out = np.ones_like(s)
    for f in factors:
        out = out * f(s)
    return out


def _c_system(factors: list[Rational]) -> control.StateSpace:
    """C(s) as a series of low-order state spaces (well conditioned)."""
    system = None
    for f in factors:
        part = control.ss(control.tf(f.num, f.den))
        system = part if system is None else control.series(system, part)
    assert system is not None
    return system


def expand(factors: Factors) -> Rational:
    """The product of factors as one rational function (for display)."""
    out = Rational(np.array([1.0]), np.array([1.0]))
    for f in factors:
        out = out * f
    return out.normalized()


class _Plant:
    """P(jω) of a model, evaluated from its dense matrices (small models)."""

    def __init__(self, model: LinearModel, input: str, output: str) -> None:
        self.m, self.c, self.k = model.dense()
        self.b = model.input_vector(input)
        self.out = model.output_vector(output)
        self.ss = plant(model, input, output)
        self.sign = plant_sign(self.ss)
        modes = analyze_modes(model, lowest=None if model.ndof <= 400 else 20)
        self.f_top = float(np.max(modes.natural_frequencies_hz))
        self.modes_hz = modes.natural_frequencies_hz

    def __call__(self, f_hz: NDArray[np.float64]) -> NDArray[np.complex128]:
        w = 2 * np.pi * np.atleast_1d(f_hz)[:, None, None]
        z = self.k[None] - w**2 * self.m[None] + 1j * w * self.c[None]
        rhs = np.broadcast_to(self.b, (z.shape[0], len(self.b)))[..., None].astype(complex)
        return np.einsum("n,fn->f", self.out, np.linalg.solve(z, rhs)[..., 0])


def _crossings(loop, f_lo: float, f_hi: float) -> tuple[list, list]:  # noqa: ANN001
    f = np.geomspace(f_lo, f_hi, 6000)
    h = loop(f)
    mag = np.abs(h)
    phase = np.unwrap(np.angle(h))

    def at(x: float) -> complex:
        return complex(loop(np.array([x]))[0])

    gains = []
    with np.errstate(divide="ignore"):
        logm = np.log(mag)
    ok = np.isfinite(logm[:-1]) & np.isfinite(logm[1:])
    for i in np.nonzero(ok & (np.sign(logm[:-1]) != np.sign(logm[1:])))[0]:
        try:
            fc = math.exp(brentq(lambda lf: math.log(abs(at(math.exp(lf)))), math.log(f[i]),
                                 math.log(f[i + 1]), xtol=1e-12))
        except ValueError:
            fc = math.sqrt(f[i] * f[i + 1])
        pm = 180.0 + math.degrees(np.angle(at(fc)))   # in (0, 360]
        gains.append((fc, pm if pm <= 180.0 else pm - 360.0))
    phases = []
    turns = np.floor((phase + math.pi) / (2 * math.pi))
    for i in np.nonzero(np.diff(turns))[0]:
        target = max(turns[i], turns[i + 1]) * 2 * math.pi - math.pi

        def g(lf: float, i: int = int(i), target: float = target) -> float:
            local = np.angle(at(math.exp(lf)))
            return (local - phase[i] + math.pi) % (2 * math.pi) - math.pi + phase[i] - target

        try:
            fp = math.exp(brentq(g, math.log(f[i]), math.log(f[i + 1]), xtol=1e-12))
        except ValueError:
            fp = math.sqrt(f[i] * f[i + 1])
        phases.append((fp, -20 * math.log10(abs(at(fp)))))
    return gains, phases


def step_metrics(t: NDArray[np.float64], y: NDArray[np.float64]) -> StepMetrics:
    """Metrics of a sampled unit-step response (definitions in :data:`DEFINITIONS`)."""
    final = float(y[-1])
    if final == 0:
        raise ModelError("the closed-loop step response settles at zero: no tracking")
    yn = y / final
    try:
        t10 = float(np.interp(0.1, *_rising(t, yn, 0.1)))
        t90 = float(np.interp(0.9, *_rising(t, yn, 0.9)))
    except ValueError:
        t10 = t90 = math.nan
    outside = np.nonzero(np.abs(yn - 1) > 0.02)[0]
    settle = float(t[outside[-1] + 1]) if len(outside) and outside[-1] + 1 < len(t) else (
        math.nan if len(outside) else 0.0)
    peak = float(np.max(y)) if final > 0 else float(np.min(y))
    return StepMetrics(rise_time_s=t90 - t10, settling_time_s=settle,
                       overshoot=max(0.0, (peak - final) / final), steady_state_error=1 - final,
                       peak=peak, final_value=final)


def _rising(t: NDArray, yn: NDArray, level: float) -> tuple[list[float], list[float]]:
    k = int(np.argmax(yn >= level))
    if yn[k] < level:
        raise ValueError
    if k == 0:
        return [level, level + 1], [float(t[0]), float(t[0])]
    return [float(yn[k - 1]), float(yn[k])], [float(t[k - 1]), float(t[k])]


def _analyze(p: _Plant, factors: list[Rational], with_step: bool, input: str,
             output: str) -> LoopAnalysis:
    sign = p.sign

    def loop(f: NDArray[np.float64]) -> NDArray[np.complex128]:
        return sign * _c_of(factors, 2j * np.pi * f) * p(f)

    gains, phases = _crossings(loop, 1e-4, 100 * p.f_top)
    c_sys = _c_system(factors)
    closed = control.feedback(control.series(sign * c_sys, p.ss), 1)
    poles = np.asarray(control.poles(closed))
    scale = float(np.max(np.abs(poles))) if len(poles) else 1.0
    stable = bool(len(poles) == 0 or np.max(poles.real) < -1e-9 * scale)
    step = None
    t = y = np.zeros(0)
    if stable and with_step:
        slowest = float(np.min(np.abs(poles.real[poles.real < 0])))
        fastest_cross = min((fc for fc, _ in gains), default=1.0)
        t_end = min(12.0 / slowest, 40.0 / fastest_cross, 60.0)
        t = np.linspace(0.0, t_end, 8001)
        y = np.asarray(control.step_response(closed, T=t).outputs).ravel()
        step = step_metrics(t, y)
    return LoopAnalysis(
        compensator=expand(factors), input=input, output=output, sign=sign, stable=stable,
        closed_loop_poles=poles,
        gain_margins_db=tuple(g for _, g in phases), phase_crossover_hz=tuple(f for f, _ in phases),
        phase_margins_deg=tuple(pm for _, pm in gains), crossover_hz=tuple(f for f, _ in gains),
        step=step, time=t, response=y,
    )


def loop_response(model: LinearModel, compensator: Rational | Factors, frequency_hz: NDArray,
                  input: str = "force", output: str = "output") -> NDArray[np.complex128]:
    """L(j2πf) = sign · C · P, the loop as analysed (negative feedback), (nfreqs,)."""
    p = _Plant(model, input, output)
    f = np.asarray(frequency_hz, dtype=float)
    return p.sign * _c_of(_as_factors(compensator), 2j * np.pi * f) * p(f)


def analyze_loop(model: LinearModel, compensator: Rational | Factors, input: str = "force",
                 output: str = "output") -> LoopAnalysis:
    """Margins, closed-loop stability and step metrics of C(s) on the model's output/input.

    ``compensator`` is a rational function or a product of them (factors keep a high-order
    compensator well conditioned).
    """
    return _analyze(_Plant(model, input, output), _as_factors(compensator), True, input,
                    output)


def _notch(f: float, zeta_zero: float, zeta_pole: float) -> Rational:
    w = 2 * math.pi * f
    return Rational(np.array([1.0 / (w * w), 2 * zeta_zero / w, 1.0]),
                    np.array([1.0 / (w * w), 2 * zeta_pole / w, 1.0]))


def design_compensator(models: Sequence[LinearModel], bandwidth_hz: float, gm_db: float,
                       pm_deg: float, input: str = "force",
                       output: str = "output") -> tuple[list[Rational], list[LoopAnalysis]]:
    """Loop shaping on the model: integrator, lead, roll-off and notches, searched.

    ``models[0]`` is the nominal plant; the compensator must also meet the margins on the
    others (perturbed plants). Candidates, simplest first: an integrator, notches at the
    nominal plant's lightly damped modes above the crossover (0, 1, 2 or 3 of them), a
    roll-off of order 1-3 at 3-12 times the crossover, and a lead at the crossover when
    the phase margin needs one. The gain puts the crossover at ``bandwidth_hz``. Returns
    the compensator as factors and its analysis on every plant.

    Raises
    ------
    ModelError
        When no candidate meets the margins on every plant, naming the best one found.
    """
    if bandwidth_hz <= 0:
        raise ModelError(f"--bandwidth {bandwidth_hz:g} Hz: expected a positive frequency")
    plants = [_Plant(m, input, output) for m in models]
    nominal = plants[0]
    wc = 2 * math.pi * bandwidth_hz
    resonances = [f for f in nominal.modes_hz if f > 1.2 * bandwidth_hz][:3]
    best: tuple[float, list[Rational], list[LoopAnalysis]] | None = None
    for notch_count in range(0, len(resonances) + 1):
        for order in (1, 2, 3):
            for ratio in (3.0, 6.0, 12.0):
                factors = [Rational(np.array([1.0]), np.array([1.0, 0.0]))]  # integrator
                factors += [_notch(f, 0.02, 0.7) for f in resonances[:notch_count]]
                factors += [Rational(np.array([1.0]), np.array([1 / (ratio * wc), 1.0]))] * order
                at_c = nominal.sign * complex(_c_of(factors, np.array([1j * wc]))[0]
                                              * nominal(np.array([bandwidth_hz]))[0])
                lead = pm_deg + 10 - (180 + (math.degrees(np.angle(at_c)) % 360 - 360))
                if lead >= 70:
                    continue
                if lead > 0:
                    a = (1 + math.sin(math.radians(lead))) / (1 - math.sin(math.radians(lead)))
                    factors.append(Rational(np.array([math.sqrt(a) / wc, 1.0]),
                                            np.array([1 / (math.sqrt(a) * wc), 1.0])))
                at_c = complex(_c_of(factors, np.array([1j * wc]))[0]
                               * nominal(np.array([bandwidth_hz]))[0])
                factors[0] = Rational(factors[0].num / abs(at_c), factors[0].den)
                results = [_analyze(p, factors, False, input, output) for p in plants]
                score = min(min(r.min_gain_margin_db - gm_db, r.min_phase_margin_deg - pm_deg)
                            if r.stable else -1e9 for r in results)
                if best is None or score > best[0]:
                    best = (score, factors, results)
                if score >= 0:
                    return factors, [_analyze(p, factors, True, input, output) for p in plants]
    if best is None:
        raise ModelError(f"no compensator of this structure gives {pm_deg:g} deg of phase "
                         f"margin at {bandwidth_hz:g} Hz (the lead it would need is over 70 deg)")
    worst = min(best[2], key=lambda r: min(r.min_gain_margin_db - gm_db,
                                           r.min_phase_margin_deg - pm_deg) if r.stable else -1e9)
    state = "" if worst.stable else ", and an unstable closed loop"
    raise ModelError(
        f"no integrator/lead/roll-off/notch compensator found with crossover {bandwidth_hz:g} Hz "
        f"and margins {gm_db:g} dB, {pm_deg:g} deg on every plant; the best reached "
        f"{worst.min_gain_margin_db:.3g} dB and {worst.min_phase_margin_deg:.3g} deg on its worst "
        f"plant{state} (try a lower bandwidth or more damping)")


@dataclass(frozen=True)
class FactoredCompensator:
    r"""C(s) as a gain, integrators, zeros and poles, in the Bode (time-constant) form

    .. math:: C(s) = K\,s^{-m}\,\frac{\prod_i (1 - s/z_i)}{\prod_j (1 - s/p_j)},

    so that K is the gain of :math:`s^m C(s)` at s = 0: for a real zero at -ω the factor is
    (1 + s/ω), for a complex pair of natural frequency ω and damping ζ it is
    (1 + 2ζ s/ω + s²/ω²).

    Attributes
    ----------
    gain : float
        K, in the units of C times s^-m.
    integrators : int
        m: poles at s = 0 less zeros at s = 0 (negative for differentiators).
    zeros, poles : complex ndarray
        The non-zero zeros z_i and poles p_j, rad/s, sorted by |·| then by imaginary part
        (a complex pair's two members are both listed).
    """

    gain: float
    integrators: int
    zeros: NDArray[np.complex128]
    poles: NDArray[np.complex128]

    def __call__(self, s: complex | NDArray[np.complex128]) -> NDArray[np.complex128]:
        s = np.asarray(s, dtype=complex)
        value = self.gain * s ** (-self.integrators) * np.ones_like(s)
        for z in self.zeros:
            value = value * (1 - s / z)
        for p in self.poles:
            value = value / (1 - s / p)
        return value


def _roots(coefficients: NDArray[Any]) -> tuple[float, int, NDArray[np.complex128]]:
    """(lowest non-zero coefficient, roots at 0, the other roots) of a polynomial."""
    c = np.trim_zeros(np.asarray(coefficients, dtype=float), "f")
    if not len(c):
        raise ModelError("the compensator has a zero numerator or denominator")
    trimmed = np.trim_zeros(c, "b")
    return float(trimmed[-1]), len(c) - len(trimmed), np.roots(trimmed).astype(complex)


def _sorted_roots(roots: list[NDArray[np.complex128]],
                  rtol: float = 1e-4) -> NDArray[np.complex128]:
    """The roots sorted by |r| then Im r; a repeated root, which np.roots returns split
    by about eps^(1/k), is put back together (roots within ``rtol`` of each other take
    their mean, real when the mean is real within ``rtol``)."""
    r = np.concatenate(roots) if roots else np.zeros(0, dtype=complex)
    r = r[np.lexsort((r.imag, np.abs(r)))]
    out = r.copy()
    done = np.zeros(len(r), dtype=bool)
    for i in range(len(r)):
        if done[i]:
            continue
        near = ~done & (np.abs(r - r[i]) <= rtol * max(abs(r[i]), 1e-300))
        mean = complex(np.mean(r[near]))
        if abs(mean.imag) <= rtol * abs(mean):
            mean = complex(mean.real, 0.0)
        out[near] = mean
        done |= near
    # real coefficients: each pair as its upper member and that member's exact conjugate
    upper = out[out.imag > 0]
    out = np.concatenate((out[out.imag == 0], upper, np.conj(upper)))
    return out[np.lexsort((out.imag, np.abs(out)))]


def factor_compensator(compensator: Rational | Factors) -> FactoredCompensator:
    """The gain, integrators, zeros and poles of C(s) (:class:`FactoredCompensator`).

    Each factor's numerator and denominator are factored on their own (the low-order
    factors a designed compensator is kept as), so no high-degree polynomial is formed.
    Roots at s = 0 are counted exactly, from the polynomials' trailing zero coefficients.
    """
    gain, integrators = 1.0, 0
    zeros: list[NDArray[np.complex128]] = []
    poles: list[NDArray[np.complex128]] = []
    for f in _as_factors(compensator):
        a, nz, z = _roots(f.num)
        b, np0, p = _roots(f.den)
        # c_n Π(s - r) = c_0 Π(1 - s/r), c_0 the lowest non-zero coefficient
        gain *= a / b
        integrators += np0 - nz
        zeros.append(z)
        poles.append(p)
    return FactoredCompensator(float(gain), integrators, _sorted_roots(zeros),
                               _sorted_roots(poles))


_SUPERSCRIPTS = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")


def _hertz(omega: float, digits: int) -> str:
    """2π·f with f in Hz, by the one number formatter (SI prefix, significant digits)."""
    return f"2π·{format_number(omega / (2 * math.pi), digits, 'Hz')}"


def _terms(roots: NDArray[np.complex128], digits: int) -> list[str]:
    """The Bode-form factor of each real root and each complex pair, repeats as powers."""
    terms: list[str] = []
    for r in roots:
        if r.imag < 0:
            continue  # the pair is written once, from its upper member
        w = abs(r)
        if r.imag == 0:
            sign = "+" if r.real < 0 else "-"
            terms.append(f"(1 {sign} s/({_hertz(w, digits)}))")
        else:
            zeta = -r.real / w
            terms.append(f"(1 + 2·{format_number(zeta, 3)}·s/({_hertz(w, digits)}) + "
                         f"(s/({_hertz(w, digits)}))²)")
    counts: dict[str, int] = {}
    for term in terms:
        counts[term] = counts.get(term, 0) + 1
    return [t if k == 1 else f"{t}{str(k).translate(_SUPERSCRIPTS)}" for t, k in counts.items()]


def format_compensator(compensator: FactoredCompensator | Rational | Factors,
                       digits: int = 4, name: str = "C(s)") -> str:
    """C(s) written as a readable product, e.g.
    ``C(s) = 2.3 · (1 + s/(2π·40 Hz)) / (s · (1 + s/(2π·300 Hz)))``.

    Zeros and poles are shown as frequencies in Hz (ω = 2π f); a complex pair as
    (1 + 2ζ·s/ω + (s/ω)²); integrators as powers of s in the denominator.
    """
    fc = (compensator if isinstance(compensator, FactoredCompensator)
          else factor_compensator(compensator))
    top = _terms(fc.zeros, digits)
    bottom = _terms(fc.poles, digits)
    m = fc.integrators
    power = "" if abs(m) == 1 else str(abs(m)).translate(_SUPERSCRIPTS)
    if m > 0:
        bottom.insert(0, f"s{power}")
    elif m < 0:
        top.insert(0, f"s{power}")
    text = f"{name} = {format_number(fc.gain, digits)}"
    if top:
        text += " · " + " · ".join(top)
    if bottom:
        text += " / " + (bottom[0] if len(bottom) == 1 else "(" + " · ".join(bottom) + ")")
    return text
