r"""Drive levels that keep the actuator in its linear range, at its damping.

The nonlinearity that matters first is the rhombus's input kinematics: a unit whose
oblique links turn by :math:`\varphi` from :math:`\theta_0` changes its input span by

.. math:: \Delta x = 2 l_1[\cos(\theta_0 + \varphi) - \cos\theta_0]
    = -2 l_1 \sin\theta_0\,\varphi\,\Big(1 + \frac{\varphi}{2\tan\theta_0} + \dots\Big),

so the second-order term is a fraction :data:`LINEARITY` of the first while
:math:`|\varphi| \le 2\,\epsilon\tan\theta_0` (for the prototype's 8°, 0.014 rad, a tenth
of the way to flat). This is where the k_x springs, the force source and the stroke stay
as the linear model has them, and well short of the snap-through at
:math:`\varphi = -\theta_0`.

:func:`linear_range` finds, from the linear model's frequency response of every unit's
rotation to the voltage (its damping included), the largest drive of each kind whose
largest rotation stays within that limit:

- a sine of amplitude A at f about an offset :math:`V_0`:
  :math:`A\,|H(f)| + |V_0|\,|H(0)| \le \varphi_{lim}`;
- a chirp from :math:`V_0` to :math:`V_0 + S` over a band (the signal is
  :math:`V_0 + S(1 - \cos\psi)/2`):
  :math:`|V_0|\,|H(0)| + \tfrac{S}{2}(|H(0)| + \max_{band}|H|) \le \varphi_{lim}`;
- a step of A: a lightly damped response overshoots to at most twice its final value,
  :math:`2A|H(0)| \le \varphi_{lim}`.

The paper's own experiment (a 0-50 V chirp, :data:`cellact.analysis.signals.EXPERIMENT_CHIRP`)
is far outside this range for the prototype at 1 % damping; it is run only when asked for by
name.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from cellact.analysis.frequency import frequency_response, log_grid
from cellact.analysis.modes import analyze_modes
from cellact.analysis.signals import EXPERIMENT_CHIRP, Signal, chirp, sine, step
from cellact.design.chain import Design
from cellact.design.rhombus import RhombusLayer
from cellact.dynamics.formulations import linearize
from cellact.dynamics.linear import LinearModel
from cellact.errors import ModelError

__all__ = ["LINEARITY", "SAMPLED_UNITS", "LinearRange", "rotation_limit", "linear_range",
           "DRIVES", "Excitation", "drive_signal"]

#: Second-order share of the input kinematics at the edge of the linear range.
LINEARITY = 0.05
#: Longer chains are checked at this many units spread evenly along the chain.
SAMPLED_UNITS = 64
_GRID = 1500


@dataclass(frozen=True)
class LinearRange:
    """The largest drives of each kind inside the linear range (V), and why.

    Attributes
    ----------
    rotation_limit : float
        :math:`\\varphi_{lim}`, rad.
    dc_gain, peak_gain : float
        Largest unit rotation per volt at DC and over the band, rad/V.
    peak_frequency_hz : float
        Where the band's largest rotation per volt is.
    band_hz : tuple of float

    The drive levels are methods: :meth:`sine`, :meth:`chirp_span`, :meth:`step`, V.
    """

    rotation_limit: float
    dc_gain: float
    peak_gain: float
    peak_frequency_hz: float
    band_hz: tuple[float, float]

    def sine(self, offset: float = 0.0) -> float:
        """Amplitude of a sine about ``offset`` volts: A|H(f)| + |offset||H(0)| = φ_lim."""
        return self._room(offset) / self.peak_gain

    def chirp_span(self, v_min: float = 0.0) -> float:
        """v_max - v_min of a chirp from ``v_min``: |v_min||H(0)| + span(|H(0)| + max|H|)/2
        = φ_lim."""
        return 2 * self._room(v_min) / (self.dc_gain + self.peak_gain)

    def step(self) -> float:
        """Amplitude of a step from 0 V: 2A|H(0)| = φ_lim."""
        return self.rotation_limit / (2 * self.dc_gain)

    def _room(self, bias: float) -> float:
        room = self.rotation_limit - abs(bias) * self.dc_gain
        if room <= 0:
            raise ModelError(f"{bias:g} V of offset alone turns a unit by "
                             f"{abs(bias) * self.dc_gain:.3g} rad, past the linear range's "
                             f"{self.rotation_limit:.3g} rad; give the level explicitly")
        return room

    def describe(self, damping: str) -> str:
        """One sentence: what limits the drive, for the output of a command."""
        return (f"the linear range at {damping}: every unit's rotation within "
                f"{self.rotation_limit:.3g} rad, where the rhombus kinematics stay within "
                f"{100 * LINEARITY:.3g} % of linear")


def rotation_limit(theta0: float) -> float:
    r""":math:`\varphi_{lim} = 2\epsilon\tan\theta_0` (module docstring), rad."""
    return 2 * LINEARITY * math.tan(theta0)


def linear_range(model: LinearModel, theta0: float, band_hz: tuple[float, float]
                 ) -> LinearRange:
    """The drives that keep ``model`` (a chain of units at ``theta0``) in its linear range.

    Parameters
    ----------
    model : LinearModel
        The linear model at rest, with its damping.
    theta0 : float
        The outermost rhombus's rest angle, rad.
    band_hz : (float, float)
        The band of the drive (a sine's frequency twice, a chirp's start and end).

    Returns
    -------
    LinearRange
    """
    f_lo, f_hi = band_hz
    modes = analyze_modes(model, lowest=None if model.ndof <= 400 else 40)
    f_modes = modes.natural_frequencies_hz
    grid = log_grid(f_lo, f_hi, _GRID) if f_hi > f_lo else np.array([f_lo])
    grid = np.unique(np.concatenate([grid, f_modes[(f_modes >= f_lo) & (f_modes <= f_hi)]]))
    units = np.unique(np.linspace(1, model.units, min(model.units, SAMPLED_UNITS))
                      .round().astype(int))
    grid = np.concatenate(([0.0], grid))  # DC first, then the band: one response per unit
    peak, where, dc_gain = 0.0, f_lo, 0.0
    for unit in units:
        h = np.abs(frequency_response(model, grid, output=f"phi_{unit}",
                                      markers=False).response[0])
        dc_gain = max(dc_gain, float(h[0]))
        k = 1 + int(np.argmax(h[1:]))
        if h[k] > peak:
            peak, where = float(h[k]), float(grid[k])
    return LinearRange(rotation_limit(theta0), dc_gain, max(peak, dc_gain), where,
                       (float(f_lo), float(f_hi)))


#: The drives :func:`drive_signal` builds; ``experiment`` is the paper's chirp of Sec. IV-B.
DRIVES = ("chirp", "experiment", "step", "sine")


@dataclass(frozen=True)
class Excitation:
    """A drive signal, its level (a chirp's v_max, a step's or sine's amplitude, V), a
    sentence on where the level came from, and the linear range's part of that sentence
    ("" when the level was given)."""

    signal: Signal
    level: float
    note: str
    range_note: str = ""


def drive_signal(design: Design, kind: str, duration: float, *,
                 amplitude: float | None = None, frequency: float = 40.0, offset: float = 0.0,
                 band_hz: tuple[float, float] = (EXPERIMENT_CHIRP["f_start"],
                                                 EXPERIMENT_CHIRP["f_end"]),
                 v_min: float = 0.0, v_max: float | None = None,
                 sweep: str = "linear") -> Excitation:
    """The drive of ``kind`` (:data:`DRIVES`); a level left ``None`` is the largest inside
    the design's linear range at its damping (:func:`linear_range`).

    ``amplitude`` is a step's or a sine's, ``v_min``/``v_max`` a chirp's bounds over
    ``band_hz``. ``experiment`` is the paper's 0.3-500 Hz, 0-50 V chirp, whatever the range.
    """
    if kind not in DRIVES:
        raise ModelError(f"--input {kind!r}: expected one of {', '.join(DRIVES)}, or a CSV file")
    if kind == "experiment":
        c = EXPERIMENT_CHIRP
        signal = chirp(duration, c["f_start"], c["f_end"], c["v_min"], c["v_max"], sweep)
        return Excitation(signal, c["v_max"], "drive: the paper's experiment (Sec. IV-B), "
                                              "whatever the linear range")
    given = v_max if kind == "chirp" else amplitude
    note, range_note = "drive: as given", ""
    level = given
    if given is None:
        band = band_hz if kind == "chirp" else (frequency, frequency)
        if kind == "sine" and frequency <= 0:
            raise ModelError(f"--frequency {frequency:g} Hz: expected a positive frequency")
        outer = design.outermost
        if not isinstance(outer, RhombusLayer):
            raise ModelError("the dynamic model needs a rhombus as the outermost layer; "
                             f"layer{design.depth} is a lumped unit")
        r = linear_range(linearize(design), outer.theta0, band)
        level = {"chirp": lambda: v_min + r.chirp_span(v_min), "step": r.step,
                 "sine": lambda: r.sine(offset)}[kind]()
        range_note = r.describe(_damping(design))
        note = (f"drive: {level:.3g} V, the largest in {range_note}; give the level to "
                "override, or --input experiment for the paper's chirp")
    assert level is not None
    if kind == "chirp":
        signal = chirp(duration, band_hz[0], band_hz[1], v_min, level, sweep)
    elif kind == "step":
        signal = step(level)
    else:
        signal = sine(level, frequency, offset)
    return Excitation(signal, level, note, range_note)


def _damping(design: Design) -> str:
    d = design.damping
    if d.model == "modal":
        return f"{d.ratio:.3g} modal damping" if d.ratio >= 0.1 else \
            f"{100 * d.ratio:.3g} % modal damping"
    return f"its {d.model} damping"
