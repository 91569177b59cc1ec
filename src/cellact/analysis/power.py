r"""Power and efficiency under a harmonic drive :math:`V(t) = V_{bias} + V_a\cos\omega t`.

The model is linearised about the bias (``docs/transducer.md``, Sec. "Power"). At each
frequency and amplitude the steady state is :math:`z = H(\omega) b_V V_a` (eq. T5) with the
wing's quadratic drag :math:`c_2|v|v` replaced by its describing function, the equivalent
viscous damper :math:`c_{eq} = \tfrac{8}{3\pi} c_2\omega|X_w|` (eq. T11) on the wing's
absolute displacement, found as the fixed point of :math:`|X_w|` (bisection: the map is
monotone). Then (eqs. T12-T16):

- amplifier: :math:`I = j\omega(C_0(1-j\tan\delta_e)V_a + b_V^T z)`,
  :math:`P = \tfrac12\mathrm{Re}(V_a^* I)`, :math:`Q_r = \tfrac12\mathrm{Im}(V_a^* I)`,
  peak current :math:`|I|`;
- load: :math:`P_{load} = \tfrac12\omega^2(z^H C_{load} z + c_{eq}|X_w|^2)` (the load's
  dampers and the drag);
- losses: structure :math:`\tfrac12\omega^2 z^H(C - C_{load})z`, dielectric
  :math:`\tfrac12\omega C_0\tan\delta_e V_a^2`, stack
  :math:`\tfrac12\omega\tan\delta_m z^H K_s z`;
- efficiency :math:`P_{load}/P`, power density :math:`P_{load}/m_{actuator}`.

Limits: the drive within the stack's voltages, and the outermost hinges' peak bending
stress, at the rotation :math:`|\varphi_{bias}| + |\varphi_a|`, below their yield strength.
Every array is (amplitudes, frequencies); the frequency axis is one batched solve.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from cellact.analysis.excitation import rotation_limit
from cellact.analysis.modes import natural_modes
from cellact.design.chain import Design
from cellact.design.load import FlappingWingLoad
from cellact.design.rhombus import RhombusLayer
from cellact.dynamics.electromechanics import (
    ElectricalPort,
    displacement_per_volt,
    electrical_port,
    port_matrices,
)
from cellact.dynamics.linear import LinearModel
from cellact.errors import DesignError, ModelError

__all__ = ["PowerResult", "OperatingPoint", "LoadTerms", "load_terms", "drive_power",
           "analyze_power", "power_map", "drive_limits", "MUSCLE_POWER_DENSITY",
           "DESCRIBING_FACTOR"]

Array = NDArray[np.float64]

#: Skeletal muscle's power per mass, W/kg: the range the issue quotes; about 50-284 W/kg in
#: J. D. W. Madden et al., "Artificial muscle technology", IEEE J. Oceanic Eng. 29 (2004),
#: Table 1 (after I. W. Hunter and S. Lafontaine, 1992).
MUSCLE_POWER_DENSITY = (50.0, 300.0)
#: The describing function of a quadratic drag: c_eq = (8 / 3π) c_2 ω |X| (eq. T11).
DESCRIBING_FACTOR = 8.0 / (3.0 * math.pi)
#: Bisection steps of the drag's fixed point: 2⁻⁶⁰ of the bracket.
_BISECTIONS = 60


@dataclass(frozen=True)
class LoadTerms:
    """The load's dissipation in a model's coordinates, energy convention.

    Attributes
    ----------
    damping : ndarray, (n, n)
        C_load: the load's linear dampers (also inside the model's C).
    wing : ndarray, (n,)
        Row of the wing's absolute displacement (zero without a flapping wing).
    drag : float
        c_2 of the wing's quadratic drag, N·s²/m².
    """

    damping: Array
    wing: Array
    drag: float = 0.0


@dataclass(frozen=True)
class OperatingPoint:
    """One (frequency, amplitude) of a power grid."""

    frequency_hz: float
    amplitude_v: float
    real_power: float
    load_power: float
    efficiency: float
    peak_current: float
    hinge_stress: float


@dataclass(frozen=True)
class PowerResult:
    """Power and efficiency over amplitudes x frequencies; every array (na, nf), SI.

    Attributes
    ----------
    frequency_hz : ndarray, (nf,)
    amplitude_v : ndarray, (na,)
        V_a, the amplitude (half the peak-to-peak) about ``bias_voltage``.
    bias_voltage : float
    real_power, reactive_power, peak_current : ndarray
        The amplifier's ½Re(V*I) (W), ½Im(V*I) (var), |I| (A), from the port (eq. T12).
    load_power : ndarray
        Into the load's dampers and the wing's drag, W (eq. T13).
    structural_loss, dielectric_loss, stack_loss : ndarray
        The other dissipations, W (eq. T14).
    efficiency, power_density : ndarray
        load power / real power; load power / actuator mass (W/kg).
    wing_amplitude : ndarray
        |X_w|, m (NaN without a wing).
    hinge_stress : ndarray
        Peak bending stress of the outermost hinges, Pa.
    rotation : ndarray
        |φ_a|, the largest unit's rotation amplitude about the bias, rad.
    rotation_limit : float
        φ_lim of the linear range (:func:`cellact.analysis.excitation.rotation_limit`): past
        it the rhombus kinematics are more than 5 % from linear, and the linear model's
        powers are no prediction of the actuator's (:meth:`linearity_note`).
    flat_rotation : float
        θ0 − |φ_bias|: a rotation amplitude this large takes the units through flat.
    quadratic_drag : bool
        Whether the load has a quadratic drag (the response is then not proportional to the
        swing).
    within_limits : bool ndarray
        Drive inside the stack's voltages and stress below yield.
    mass : float
        Actuator mass, kg.
    resonances_hz : ndarray
        Short-circuit natural frequencies at the bias.
    yield_strength : float or None
    voltage_range : (float, float)
    notes : tuple of str
        Warnings: a load that takes no power, no yield strength to limit the stress.
    stack_share : str
        What the mechanical loss tangent acts on (eq. T5).
    """

    frequency_hz: Array
    amplitude_v: Array
    bias_voltage: float
    real_power: Array
    reactive_power: Array
    peak_current: Array
    load_power: Array
    structural_loss: Array
    dielectric_loss: Array
    stack_loss: Array
    wing_amplitude: Array
    hinge_stress: Array
    within_limits: NDArray[np.bool_]
    mass: float
    resonances_hz: Array
    yield_strength: float | None
    voltage_range: tuple[float, float]
    notes: tuple[str, ...] = field(default_factory=tuple)
    stack_share: str = ""
    rotation: Array = field(default_factory=lambda: np.zeros((0, 0)))
    rotation_limit: float = math.inf
    flat_rotation: float = math.inf
    quadratic_drag: bool = False

    def linearity_note(self, i: int = 0, j: int = 0) -> str | None:
        """A warning when point (i, j) turns the units past the linear range, with the swing
        that would stay inside it; None inside it."""
        ratio = float(self.rotation[i, j]) / self.rotation_limit
        if not ratio > 1:
            return None
        inside = 2 * float(self.amplitude_v[i]) / ratio
        flat = (", past flat (the rhombus would snap through)"
                if self.rotation[i, j] >= self.flat_rotation else "")
        return (f"at {2 * float(self.amplitude_v[i]):.4g} V peak to peak and "
                f"{float(self.frequency_hz[j]):.4g} Hz the units turn {ratio:.3g} x the "
                f"linear range ({self.rotation_limit:.3g} rad){flat}: these are the linear "
                f"model's powers, not a prediction of the actuator's; it needs a swing "
                f"below {inside:.3g} V peak to peak" + (
                    " (less with the wing's quadratic drag, which weakens at smaller swings)"
                    if self.quadratic_drag else ""))

    @property
    def losses(self) -> Array:
        """Every dissipation but the load's, W (na, nf)."""
        return self.structural_loss + self.dielectric_loss + self.stack_loss

    @property
    def dissipated(self) -> Array:
        """Load power plus losses, from the state, W: equal to ``real_power`` (eq. T15)."""
        return self.load_power + self.losses

    @property
    def efficiency(self) -> Array:
        """P_load / P_real (eq. T16); 0 where no real power flows."""
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(self.real_power > 0, self.load_power / self.real_power, 0.0)

    @property
    def power_density(self) -> Array:
        """P_load per actuator mass, W/kg."""
        return self.load_power / self.mass

    def point(self, i: int, j: int) -> OperatingPoint:
        """The (amplitude i, frequency j) point."""
        return OperatingPoint(float(self.frequency_hz[j]), float(self.amplitude_v[i]),
                              float(self.real_power[i, j]), float(self.load_power[i, j]),
                              float(self.efficiency[i, j]), float(self.peak_current[i, j]),
                              float(self.hinge_stress[i, j]))

    def _best(self, values: Array) -> OperatingPoint | None:
        ok = self.within_limits & np.isfinite(values)
        if not np.any(ok) or not np.any(self.load_power[ok] > 0):
            return None  # nothing inside the limits, or a load that takes no power
        i, j = np.unravel_index(int(np.argmax(np.where(ok, values, -np.inf))), values.shape)
        return self.point(int(i), int(j))

    @property
    def best_efficiency(self) -> OperatingPoint | None:
        """The point of highest efficiency within the limits (None if none is, or if the
        load takes no power anywhere)."""
        return self._best(self.efficiency)

    @property
    def largest_power(self) -> OperatingPoint | None:
        """The point of largest load power within the limits (None as for
        :attr:`best_efficiency`)."""
        return self._best(self.load_power)

    def to_dataset(self):  # noqa: ANN201
        """The result as an ``xarray.Dataset`` (SI, units in the attributes)."""
        import xarray as xr

        dims = ("amplitude", "frequency")
        data = {name: (dims, getattr(self, name), {"units": unit}) for name, unit in (
            ("real_power", "W"), ("reactive_power", "var"), ("peak_current", "A"),
            ("load_power", "W"), ("structural_loss", "W"), ("dielectric_loss", "W"),
            ("stack_loss", "W"), ("efficiency", "1"), ("power_density", "W/kg"),
            ("wing_amplitude", "m"), ("hinge_stress", "Pa"))}
        data["within_limits"] = (dims, self.within_limits, {})
        return xr.Dataset(
            data, coords={"frequency": ("frequency", self.frequency_hz, {"units": "Hz"}),
                          "amplitude": ("amplitude", self.amplitude_v, {"units": "V"})},
            attrs={"bias_voltage_V": self.bias_voltage, "mass_kg": self.mass,
                   "notes": "; ".join(self.notes)})


def load_terms(design: Design, model: LinearModel) -> LoadTerms:
    """The load's dampers and the wing's drag in ``model``'s coordinates (energy
    convention): the ground damper on the attachment, each chain damper between its mass and
    the one before (the attachment for the first)."""
    n = model.ndof
    damping = np.zeros((n, n))
    wing = np.zeros(n)
    if design.load is None:
        return LoadTerms(damping, wing)
    net = design.load.network()
    attach = model.output_vector("load")
    damping += net.ground_damping * np.outer(attach, attach)
    before = attach
    for j, (_, _, c) in enumerate(net.chain, start=1):
        row = model.output_vector(f"load_{j}")
        rel = row - before
        damping += c * np.outer(rel, rel)
        before = row
    drag = 0.0
    if isinstance(design.load, FlappingWingLoad):
        wing = model.output_vector("load_1")
        drag = float(design.load.wing_drag)
    return LoadTerms(damping, wing, drag)


def drive_limits(design: Design, bias_voltage: float) -> tuple[float, float, float]:
    """(lowest, highest, largest amplitude): the stack's voltages (0 V and its maximum: the
    stacks are driven unipolar) and the largest V_a about ``bias_voltage`` inside them."""
    low, high = 0.0, float(design.stack.max_voltage)
    return low, high, max(0.0, min(bias_voltage - low, high - bias_voltage))


def _drag_fixed_point(h_b: np.ndarray, g: np.ndarray, va: Array, kappa: Array) -> Array:
    r"""|X| with :math:`|X| = |h_b| V_a / |1 + j\omega\kappa|X| g|`, (na, nf) (eq. T11).

    ``kappa`` = (8/3π) c_2 ω, (nf,); ``g`` already times jω. The right side falls with
    |X| (the drag is passive, Re(jωg) ≥ 0), so the root is unique in [0, |h_b| V_a].
    """
    top = np.abs(h_b)[None, :] * va[:, None]                        # (na, nf)
    lo, hi = np.zeros_like(top), top.copy()
    for _ in range(_BISECTIONS):
        mid = 0.5 * (lo + hi)
        f = top / np.abs(1 + kappa[None, :] * mid * g[None, :]) - mid
        lo, hi = np.where(f > 0, mid, lo), np.where(f > 0, hi, mid)
    return 0.5 * (lo + hi)


def drive_power(design: Design, model: LinearModel, port: ElectricalPort,
                frequency_hz: Array, amplitude_v: Array) -> PowerResult:
    """Power and efficiency of ``model`` (linearised at its bias) over amplitudes x
    frequencies (eqs. T10-T16).

    Raises
    ------
    ModelError
        For a non-positive frequency or a negative amplitude.
    """
    freqs = np.atleast_1d(np.asarray(frequency_hz, dtype=float))
    va = np.atleast_1d(np.asarray(amplitude_v, dtype=float))
    if freqs.ndim != 1 or not np.all(freqs > 0):
        raise ModelError("the power needs one-dimensional positive frequencies")
    if va.ndim != 1 or not np.all(va >= 0):
        raise ModelError("the power needs one-dimensional non-negative amplitudes")
    omega = 2 * math.pi * freqs
    terms = load_terms(design, model)
    m, c, k = port_matrices(model)
    rhs = np.column_stack((port.coupling, terms.wing))
    u = displacement_per_volt(model, port, omega, rhs=rhs)           # (nf, n, 2)
    u_b, u_w = u[..., 0], u[..., 1]
    h_b, g = u_b @ terms.wing, u_w @ terms.wing                      # (nf,)
    jw = 1j * omega
    kappa = DESCRIBING_FACTOR * terms.drag * omega
    if terms.drag > 0:
        x_abs = _drag_fixed_point(h_b, jw * g, va, kappa)            # (na, nf)
        c_eq = kappa[None, :] * x_abs
        x_w = h_b[None, :] * va[:, None] / (1 + c_eq * (jw * g)[None, :])
    else:
        c_eq = np.zeros((len(va), len(freqs)))
        x_w = h_b[None, :] * va[:, None]
    # z = V_a H b - H w (jω c_eq X_w)  (Sherman-Morrison on the rank-one drag), (na, nf, n)
    z = (va[:, None, None] * u_b[None] - (jw[None, :] * c_eq * x_w)[..., None] * u_w[None])
    current = jw[None, :] * (port.complex_capacitance * va[:, None] + z @ port.coupling)
    s = 0.5 * va[:, None] * current                                  # ½ V* I, V_a real
    w2 = (omega**2)[None, :]

    def quad(mat: Array) -> Array:
        return np.einsum("afi,ij,afj->af", z.conj(), mat, z).real

    load = 0.5 * w2 * (quad(terms.damping) + c_eq * np.abs(x_w) ** 2)
    structural = 0.5 * w2 * quad(c - terms.damping)
    dielectric = 0.5 * omega[None, :] * port.blocked_capacitance * \
        port.dielectric_loss_tangent * va[:, None] ** 2
    stack = 0.5 * omega[None, :] * port.mechanical_loss_tangent * quad(port.stack_stiffness)
    # limits: voltages, and the outermost hinges at |φ_bias| + |φ_a|
    bias = float(model.operating_point.get("bias_voltage", 0.0))
    low, high, _ = drive_limits(design, bias)
    volts_ok = (bias - va >= low - 1e-9) & (bias + va <= high + 1e-9)          # (na,)
    assert model.to_paper is not None
    rows = model.to_paper.toarray()[0::2]                            # φ_i rows, (N, n)
    phi = np.max(np.abs(z @ rows.T), axis=-1)                        # (na, nf)
    peak = abs(float(model.operating_point.get("phi", 0.0))) + phi
    outer = design.outermost
    if not isinstance(outer, RhombusLayer):  # linearize refuses a lumped outermost layer
        raise ModelError("the hinge stress needs a rhombus as the outermost layer")
    notes: list[str] = []
    hinges = [outer.apex_hinge] if outer.corner_flexure is None else [outer.apex_hinge,
                                                                      outer.corner_hinge]
    stress = np.max([h.bending_stress(peak) for h in hinges], axis=0)
    yields = [h.yield_strength for h in hinges if h.yield_strength is not None]
    sigma_y = min(yields) if yields else None
    stress_ok = np.ones_like(peak, dtype=bool) if sigma_y is None else stress <= sigma_y
    if sigma_y is None:
        notes.append("no yield strength given: the hinge stress is not limited")
    if design.load is None or not (np.any(terms.damping) or terms.drag):
        notes.append("the design's load dissipates nothing (no load damper or wing drag): "
                     "the load power and efficiency are zero")
    w2s, _ = natural_modes(model)
    return PowerResult(
        frequency_hz=freqs, amplitude_v=va, bias_voltage=bias, real_power=s.real,
        reactive_power=s.imag, peak_current=np.abs(current), load_power=load,
        structural_loss=structural, dielectric_loss=np.broadcast_to(dielectric, load.shape).copy(),
        stack_loss=stack,
        wing_amplitude=np.abs(x_w) if np.any(terms.wing) else np.full(load.shape, np.nan),
        hinge_stress=stress, within_limits=volts_ok[:, None] & stress_ok,
        mass=float(design.mass),
        resonances_hz=np.sqrt(np.clip(w2s, 0.0, None)) / (2 * math.pi),
        yield_strength=sigma_y, voltage_range=(low, high), notes=tuple(notes),
        stack_share=port.stack_share, rotation=phi, rotation_limit=rotation_limit(outer.theta0),
        flat_rotation=outer.theta0 - abs(float(model.operating_point.get("phi", 0.0))),
        quadratic_drag=bool(terms.drag))


def analyze_power(design: Design, frequency_hz: Array | None = None,
                  amplitude_v: Array | None = None, bias_voltage: float | None = None,
                  formulation: str = "derived") -> PowerResult:
    """Power and efficiency of a design, linearised at ``bias_voltage`` (default: half the
    stack's maximum, the middle of a unipolar 0-V_max drive).

    ``frequency_hz`` defaults to the first short-circuit resonance at the bias;
    ``amplitude_v`` to the largest amplitude inside the stack's voltages.

    Raises
    ------
    DesignError
        Without a usable stack capacitance, or a bias outside the stack's voltages.
    """
    from cellact.dynamics.electromechanics import blocked_capacitance, check_port_size
    from cellact.dynamics.formulations import linearize

    blocked_capacitance(design.stack)
    check_port_size(design)
    bias = design.stack.max_voltage / 2 if bias_voltage is None else float(bias_voltage)
    low, high, largest = drive_limits(design, bias)
    if not low <= bias <= high:
        raise DesignError(f"bias = {bias:g} V: expected a voltage from {low:g} V to the "
                          f"stack's maximum of {high:g} V")
    model = linearize(design, formulation, bias)
    port = electrical_port(design, model)
    if frequency_hz is None:
        w2, _ = natural_modes(model, lowest=1)
        frequency_hz = np.array([math.sqrt(max(float(w2[0]), 0.0)) / (2 * math.pi)])
    if amplitude_v is None:
        amplitude_v = np.array([largest])
    return drive_power(design, model, port, np.asarray(frequency_hz, dtype=float),
                       np.asarray(amplitude_v, dtype=float))


def power_map(design: Design, band_hz: tuple[float, float], points: int = 200,
              amplitudes: int = 16, bias_voltage: float | None = None,
              formulation: str = "derived") -> PowerResult:
    """Power over a grid for the best points: ``points`` log-spaced frequencies over
    ``band_hz`` with the short- and open-circuit frequencies inside the band added (where
    efficiency and power peak, between grid points), times ``amplitudes`` amplitudes from
    1/``amplitudes`` of the largest inside the stack's voltages to it.

    Raises
    ------
    DesignError
        As :func:`analyze_power`, or for a bias at a voltage limit (no swing fits).
    ModelError
        For a bad band or too few points.
    """
    from cellact.analysis.frequency import log_grid
    from cellact.dynamics.electromechanics import (
        blocked_capacitance,
        check_port_size,
        open_circuit_modes,
    )
    from cellact.dynamics.formulations import linearize

    blocked_capacitance(design.stack)
    check_port_size(design)
    bias = design.stack.max_voltage / 2 if bias_voltage is None else float(bias_voltage)
    _, _, largest = drive_limits(design, bias)
    if not largest > 0:
        raise DesignError(f"bias = {bias:g} V: at a limit of the stack's voltages, so no "
                          "swing fits; expected a bias inside them")
    if amplitudes < 1:
        raise ModelError(f"amplitudes = {amplitudes}: expected at least 1")
    grid = log_grid(band_hz[0], band_hz[1], points)
    model = linearize(design, formulation, bias)
    port = electrical_port(design, model)
    w2 = np.concatenate((natural_modes(model)[0], open_circuit_modes(model, port)[0]))
    marks = np.sqrt(np.clip(w2, 0.0, None)) / (2 * math.pi)
    marks = marks[(marks > grid[0]) & (marks < grid[-1])]
    freqs = np.union1d(grid, marks)
    amps = largest * np.arange(1, amplitudes + 1) / amplitudes
    return analyze_power(design, freqs, amps, bias, formulation)
