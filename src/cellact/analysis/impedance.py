r"""Electrical admittance of the actuator, and its resonances, antiresonances and coupling.

What an impedance analyzer would measure across the stacks' terminals
(``docs/transducer.md``):

- :math:`Y(j\omega)` over a band (eq. T6, :func:`cellact.dynamics.electromechanics.admittance`);
- the short-circuit resonances :math:`f_s` (V = 0): the mechanical modes, as ``cellact modes``
  gives them;
- the open-circuit antiresonances :math:`f_p` (Q = 0): the modes of
  :math:`K + b_V b_V^T/C_0` (eq. T7);
- the effective coupling of each mode, :math:`k_{eff}^2 = (f_p^2 - f_s^2)/f_p^2` (eq. T8,
  IEEE Std 176).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from cellact.analysis.modes import natural_modes
from cellact.design.chain import Design
from cellact.dynamics.electromechanics import (
    ElectricalPort,
    admittance,
    electrical_port,
    open_circuit_modes,
    port_matrices,
)
from cellact.dynamics.linear import LinearModel
from cellact.errors import ModelError

__all__ = ["ImpedanceResult", "impedance", "analyze_impedance"]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class ImpedanceResult:
    """The electrical port over a frequency band.

    Attributes
    ----------
    frequency_hz : ndarray, (nf,)
    admittance : complex ndarray, (nf,)
        Y = I/V, S (eq. T6).
    resonances_hz : ndarray, (n,)
        Short-circuit natural frequencies f_s, every mode, ascending.
    antiresonances_hz : ndarray, (n,)
        Open-circuit natural frequencies f_p, every mode, ascending (eq. T7).
    coupling : ndarray, (n,)
        Effective coupling k_eff of each mode, :math:`\\sqrt{(f_p^2 - f_s^2)/f_p^2}` (eq. T8).
    blocked_capacitance, free_capacitance : float
        C_0 and the datasheet C_p of all the stacks, F.
    model_free_capacitance : float
        The low-frequency capacitance the model implies, :math:`C_0 + b_V^T K^{-1} b_V`, F
        (eq. T9): equal to ``free_capacitance`` only when the mechanics lets every stack
        expand freely.
    stacks : int
    formulation : str
    bias_voltage : float
    dielectric_loss_tangent, mechanical_loss_tangent : float
    notes : tuple of str
    stack_share : str
        What the mechanical loss tangent acts on (eq. T5).
    """

    frequency_hz: Array
    admittance: NDArray[np.complex128]
    resonances_hz: Array
    antiresonances_hz: Array
    coupling: Array
    blocked_capacitance: float
    free_capacitance: float
    model_free_capacitance: float
    stacks: int
    formulation: str = "derived"
    bias_voltage: float = 0.0
    dielectric_loss_tangent: float = 0.0
    mechanical_loss_tangent: float = 0.0
    notes: tuple[str, ...] = ()
    stack_share: str = ""

    @property
    def impedance(self) -> NDArray[np.complex128]:
        """Z = 1/Y, Ω, (nf,)."""
        return 1.0 / self.admittance

    @property
    def magnitude(self) -> Array:
        """|Y|, S, (nf,)."""
        return np.abs(self.admittance)

    @property
    def phase_deg(self) -> Array:
        """Phase of Y, degrees (+90 for a pure capacitance), (nf,)."""
        return np.degrees(np.angle(self.admittance))

    def in_band(self) -> NDArray[np.bool_]:
        """Which modes have their resonance or antiresonance inside the band, (n,)."""
        lo, hi = self.frequency_hz[0], self.frequency_hz[-1]
        return (((self.resonances_hz >= lo) & (self.resonances_hz <= hi))
                | ((self.antiresonances_hz >= lo) & (self.antiresonances_hz <= hi)))

    def to_dataset(self):  # noqa: ANN201
        """The result as an ``xarray.Dataset`` (SI, units in the attributes)."""
        import xarray as xr

        y = self.admittance
        return xr.Dataset(
            {"admittance_real": ("frequency", y.real, {"units": "S"}),
             "admittance_imag": ("frequency", y.imag, {"units": "S"}),
             "admittance_magnitude": ("frequency", np.abs(y), {"units": "S"}),
             "admittance_phase": ("frequency", self.phase_deg, {"units": "deg"}),
             "resonance": ("mode", self.resonances_hz, {"units": "Hz",
                                                        "circuit": "short (V = 0)"}),
             "antiresonance": ("mode", self.antiresonances_hz, {"units": "Hz",
                                                                "circuit": "open (Q = 0)"}),
             "coupling": ("mode", self.coupling, {"units": "1", "name": "k_eff"})},
            coords={"frequency": ("frequency", self.frequency_hz, {"units": "Hz"}),
                    "mode": ("mode", np.arange(1, len(self.resonances_hz) + 1))},
            attrs={"blocked_capacitance_F": self.blocked_capacitance,
                   "free_capacitance_F": self.free_capacitance,
                   "model_free_capacitance_F": self.model_free_capacitance,
                   "stacks": self.stacks, "formulation": self.formulation,
                   "bias_voltage_V": self.bias_voltage,
                   "dielectric_loss_tangent": self.dielectric_loss_tangent,
                   "mechanical_loss_tangent": self.mechanical_loss_tangent,
                   "notes": "; ".join(self.notes)})


def impedance(model: LinearModel, port: ElectricalPort,
              frequency_hz: Array) -> ImpedanceResult:
    """The admittance of ``model`` with its electrical ``port`` (eqs. T6-T9).

    Raises
    ------
    ModelError
        For an empty or non-positive frequency axis.
    """
    freqs = np.asarray(frequency_hz, dtype=float)
    if freqs.ndim != 1 or not len(freqs) or not np.all(freqs > 0):
        raise ModelError("the admittance needs a one-dimensional axis of positive frequencies")
    y = admittance(model, port, freqs)
    w2_s, _ = natural_modes(model)                                   # short circuit, eq. T7
    w2_p, _ = open_circuit_modes(model, port)
    f_s = np.sqrt(np.clip(w2_s, 0.0, None)) / (2 * math.pi)
    f_p = np.sqrt(np.clip(w2_p, 0.0, None)) / (2 * math.pi)
    with np.errstate(invalid="ignore", divide="ignore"):
        k_eff = np.sqrt(np.clip((f_p**2 - f_s**2) / f_p**2, 0.0, None))  # eq. T8
    _, _, k = port_matrices(model)
    static = float(port.coupling @ np.linalg.solve(k, port.coupling))
    notes: list[str] = []
    return ImpedanceResult(
        frequency_hz=freqs, admittance=y, resonances_hz=f_s, antiresonances_hz=f_p,
        coupling=k_eff, blocked_capacitance=port.blocked_capacitance,
        free_capacitance=port.free_capacitance,
        model_free_capacitance=port.blocked_capacitance + static, stacks=port.stacks,
        formulation=model.formulation,
        bias_voltage=float(model.operating_point.get("bias_voltage", 0.0)),
        dielectric_loss_tangent=port.dielectric_loss_tangent,
        mechanical_loss_tangent=port.mechanical_loss_tangent, notes=tuple(notes),
        stack_share=port.stack_share)


def analyze_impedance(design: Design, frequency_hz: Array, formulation: str = "derived",
                      bias_voltage: float = 0.0) -> ImpedanceResult:
    """The admittance of a design over ``frequency_hz``, linearised at ``bias_voltage``.

    Raises
    ------
    DesignError
        Without a usable stack capacitance (:func:`~cellact.dynamics.electromechanics.
        blocked_capacitance`).
    ModelError
        When the formulation cannot describe the design.
    """
    from cellact.dynamics.electromechanics import blocked_capacitance, check_port_size
    from cellact.dynamics.formulations import linearize

    blocked_capacitance(design.stack)  # the design's fault first, before any model
    check_port_size(design)
    model = linearize(design, formulation, bias_voltage)
    return impedance(model, electrical_port(design, model), frequency_hz)
