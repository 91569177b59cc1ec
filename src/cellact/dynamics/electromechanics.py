r"""The electrical port of the linear model: the stacks as a linear piezoelectric transducer.

A lumped IEEE Std 176 transducer (``docs/transducer.md``, eqs. T1-T6): the co-energy of the
actuator with the voltage V across all its stacks in parallel is

.. math:: W^* = \tfrac12 C_0 V^2 + V\, b_V^T z - \tfrac12 z^T K z + T(\dot z),

so the same generalized force per volt :math:`b_V` that drives the mechanics collects the
charge (reciprocity),

.. math:: Q = C_0 V + b_V^T z \qquad \text{(eq. T2, energy convention)},

with :math:`C_0` the blocked (clamped) capacitance of the stacks. In a model of the
``paper`` convention (M, K and b half the true ones, ``LinearModel.energy_factor`` = 2),
the charge is :math:`C_0V + e\,b_p^T z` with e the energy factor (eq. T3).

Losses: the dielectric loss tangent makes :math:`C_0 \to C_0(1 - j\tan\delta_e)`; the
mechanical loss tangent acts as hysteretic damping on the stacks' share of the stiffness,
:math:`K \to K + j\tan\delta_m K_s` (eq. T5), where :math:`K_s` is the part of K due to the
springs :math:`k_x` of the units inside (the stacks in series with the inner layers; see
:func:`stack_stiffness`).

Everything here is SI and solved for a whole frequency axis at once (dense batched solves,
models of up to :data:`DENSE_PORT_LIMIT` coordinates).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sl
from numpy.typing import NDArray

from cellact.design.chain import Design
from cellact.design.stack import PZTStack
from cellact.dynamics.linear import LinearModel
from cellact.errors import DesignError, ModelError
from cellact.units import format_quantity

__all__ = ["ElectricalPort", "stack_count", "blocked_capacitance", "stack_stiffness",
           "electrical_port", "port_matrices", "displacement_per_volt", "admittance",
           "open_circuit_modes", "check_port_size", "DENSE_PORT_LIMIT"]

Array = NDArray[np.float64]
CArray = NDArray[np.complex128]

#: The port is solved densely (all frequencies at once) up to this many coordinates.
DENSE_PORT_LIMIT = 600
#: Complex entries of (frequencies x n x n) solved at once.
_CHUNK = 1 << 22


@dataclass(frozen=True)
class ElectricalPort:
    r"""The electrical side of an actuator's linear model, SI, energy convention.

    Attributes
    ----------
    stacks : int
        Stacks in the whole actuator, all electrically in parallel.
    free_capacitance : float
        Datasheet (free, low-frequency) capacitance of all the stacks, F.
    blocked_capacitance : float
        :math:`C_0 = N_s (C_p - k_{pzt}\beta^2)`, F (eq. T1).
    coupling : ndarray, (n,)
        :math:`b_V` in the energy convention: generalized force per volt, and charge per
        unit of z (eq. T2), C/m or C/rad per coordinate.
    stack_stiffness : ndarray, (n, n)
        :math:`K_s`, the stacks' share of K in the energy convention (eq. T5).
    dielectric_loss_tangent, mechanical_loss_tangent : float
        :math:`\tan\delta_e`, :math:`\tan\delta_m`.
    stack_share : str
        How :math:`K_s` was found (shown with results).
    """

    stacks: int
    free_capacitance: float
    blocked_capacitance: float
    coupling: Array
    stack_stiffness: Array
    dielectric_loss_tangent: float = 0.0
    mechanical_loss_tangent: float = 0.0
    stack_share: str = ""

    @property
    def complex_capacitance(self) -> complex:
        r""":math:`C_0 (1 - j\tan\delta_e)`, F (eq. T4)."""
        return self.blocked_capacitance * (1 - 1j * self.dielectric_loss_tangent)

    def lossless(self) -> ElectricalPort:
        """The same port with both loss tangents zero."""
        return dataclasses.replace(self, dielectric_loss_tangent=0.0,
                                   mechanical_loss_tangent=0.0)


def stack_count(design: Design) -> int:
    """Stacks in the whole actuator: the chain's units times the units inside each rhombus
    layer (a lumped layer holds one stack), as the statics combines them."""
    count = design.chain.units
    for layer in design.layers:
        if layer.kind == "rhombus":
            count *= layer.units_inside
    return int(count)


def blocked_capacitance(stack: PZTStack) -> float:
    r"""Blocked capacitance of one stack, :math:`C_p - k_{pzt}\beta^2`, F (eq. T1).

    Raises
    ------
    DesignError
        Without ``stack.capacitance``, or when it is not above :math:`k_{pzt}\beta^2` (the
        coupling :math:`k^2 = k_{pzt}\beta^2/C_p` would be 1 or more).
    """
    if stack.capacitance is None:
        raise DesignError("stack.capacitance: missing; the electrical port needs the free "
                          "capacitance of one stack (its datasheet value), e.g. "
                          'capacitance = "0.6 uF"')
    motional = stack.stiffness * stack.displacement_per_volt**2
    if not stack.capacitance > motional:
        raise DesignError(
            f"stack.capacitance = {format_quantity(stack.capacitance, 'capacitance', 4)}: "
            f"expected more than k_pzt β² = {format_quantity(motional, 'capacitance', 4)} "
            "(blocked force x free displacement / V_max²); otherwise the stack's coupling "
            "k² = k_pzt β²/C would be 1 or more")
    return float(stack.capacitance - motional)


def stack_stiffness(design: Design, model: LinearModel) -> tuple[Array, str]:
    r"""(K_s, how): the part of the model's K due to the springs :math:`k_x` of the units
    inside, in the energy convention (whatever the model's), dense (n, n) (eq. T5).

    K is linear in :math:`k_x` at a given configuration, so for the ``derived``
    formulation :math:`K_s = K - K|_{k_x = 0}` at the same operating point; for the
    ``paper`` formulation it is eq. (14)'s term :math:`k_x l_1^2\sin^2\theta_0` on φ.
    :math:`k_x` holds the stacks in series with the inner layers' flexures: the loss tangent
    on all of it is an upper bound on the stacks' own loss.
    """
    from cellact.dynamics.chain import ChainModel
    from cellact.dynamics.formulations import banded_to_sparse, chain_model
    from cellact.dynamics.parameters import unit_parameters

    params = unit_parameters(design)
    if model.formulation == "paper":
        ks = np.zeros((model.ndof, model.ndof))
        ks[0, 0] = params.k_x * params.l1**2 * math.sin(params.theta0) ** 2
        return model.energy_factor * ks, "k_x l1² sin²θ0 of eq. (14)"
    if model.formulation != "derived":
        return (model.energy_factor * model.stiffness.toarray(),
                "the whole K (no separate stack term)")
    full = chain_model(design)
    f_bias = params.drive_sign * params.force_per_volt * model.operating_point.get(
        "bias_voltage", 0.0)
    q_star = full.equilibrium(f_bias)
    soft = ChainModel(dataclasses.replace(params, k_x=0.0), design.chain.units, full.load)
    k_rest = banded_to_sparse(soft.junction_stiffness(q_star, f_bias))
    k_full = banded_to_sparse(full.junction_stiffness(q_star, f_bias))
    ks = (k_full - k_rest).toarray()
    return ks, "the k_x springs of the units inside, stacks and inner flexures"


def electrical_port(design: Design, model: LinearModel) -> ElectricalPort:
    """The electrical port of ``model`` (a linearisation of ``design``), eqs. T1-T5.

    Raises
    ------
    DesignError
        When the design gives no stack capacitance, or one at or below k_pzt β².
    """
    per_stack = blocked_capacitance(design.stack)
    _check_size(model)  # before K_s, which is formed densely
    count = stack_count(design)
    assert design.stack.capacitance is not None  # checked by blocked_capacitance
    e = model.energy_factor
    ks, how = stack_stiffness(design, model)
    return ElectricalPort(
        stacks=count, free_capacitance=count * design.stack.capacitance,
        blocked_capacitance=count * per_stack,
        coupling=e * np.asarray(model.input_vector("voltage"), dtype=float),
        stack_stiffness=ks,
        dielectric_loss_tangent=float(design.stack.dielectric_loss_tangent),
        mechanical_loss_tangent=float(design.stack.mechanical_loss_tangent),
        stack_share=how)


def check_port_size(design: Design) -> None:
    """Refuse, before a model is built, a design whose model is too large for the dense
    port: every unit of the chain has at least two coordinates.

    Raises
    ------
    ModelError
        For a chain of more than half :data:`DENSE_PORT_LIMIT` units.
    """
    units = design.chain.units
    if 2 * units > DENSE_PORT_LIMIT:
        raise ModelError(f"the electrical port of a chain of {units:,} units (at least "
                         f"{2 * units:,} coordinates): it is solved densely, for up to "
                         f"{DENSE_PORT_LIMIT} coordinates ({DENSE_PORT_LIMIT // 2} units)")


def _check_size(model: LinearModel) -> None:
    """Refuse a model too large for the dense port (before any n x n array is formed)."""
    if model.ndof > DENSE_PORT_LIMIT:
        raise ModelError(f"the electrical port of a {model.ndof}-coordinate model: it is "
                         f"solved densely, for up to {DENSE_PORT_LIMIT} coordinates")


def port_matrices(model: LinearModel) -> tuple[Array, Array, Array]:
    """(M, C, K) of ``model`` in the energy convention, dense (n, n) each.

    Raises
    ------
    ModelError
        For a model of more than :data:`DENSE_PORT_LIMIT` coordinates.
    """
    _check_size(model)
    e = model.energy_factor
    return tuple(e * x for x in model.dense())  # type: ignore[return-value]


def displacement_per_volt(model: LinearModel, port: ElectricalPort, omega: Array,
                          extra_damping: Array | None = None,
                          rhs: Array | None = None) -> CArray:
    r"""z per volt, :math:`(K + j\tan\delta_m K_s - \omega^2 M + j\omega C)^{-1} b_V`
    (eq. T5), for every ω at once.

    Parameters
    ----------
    model : LinearModel
    port : ElectricalPort
    omega : ndarray, (nf,)
        Angular frequencies, rad/s.
    extra_damping : ndarray, (n, n), optional
        A viscous damping added to C (energy convention), e.g. the equivalent linear
        damping of a quadratic drag.
    rhs : ndarray, (n, r), optional
        Right-hand sides instead of :math:`b_V`; the result is then (nf, n, r).

    Returns
    -------
    ndarray, complex, (nf, n) (or (nf, n, r) with ``rhs``)
    """
    m, c, k = port_matrices(model)
    if extra_damping is not None:
        c = c + extra_damping
    kc = k + 1j * port.mechanical_loss_tangent * port.stack_stiffness
    b = port.coupling[:, None] if rhs is None else np.asarray(rhs)
    w = np.asarray(omega, dtype=float)
    n = model.ndof
    step = max(1, _CHUNK // max(1, n * n))
    out = np.empty((len(w), n, b.shape[1]), dtype=complex)
    for i in range(0, len(w), step):  # chunks of frequencies: bounded memory
        ww = w[i:i + step, None, None]
        a = kc[None] - ww**2 * m[None] + 1j * ww * c[None]          # (nf, n, n)
        out[i:i + step] = np.linalg.solve(a, np.broadcast_to(b, (len(ww), n, b.shape[1])))
    return out[..., 0] if rhs is None else out


def admittance(model: LinearModel, port: ElectricalPort, frequency_hz: Array,
               extra_damping: Array | None = None) -> CArray:
    r"""Electrical admittance :math:`Y(j\omega) = I/V`, S, over a frequency axis (eq. T6):

    .. math:: Y = j\omega C_0(1 - j\tan\delta_e) + j\omega\, b_V^T
              (K + j\tan\delta_m K_s - \omega^2M + j\omega C)^{-1} b_V.

    Returns
    -------
    ndarray, complex, (nf,)
    """
    omega = 2 * math.pi * np.asarray(frequency_hz, dtype=float)
    z = displacement_per_volt(model, port, omega, extra_damping)      # (nf, n)
    return 1j * omega * (port.complex_capacitance + z @ port.coupling)


def open_circuit_modes(model: LinearModel, port: ElectricalPort) -> tuple[Array, Array]:
    r"""(ω², Z) of the open-circuit port (Q = 0, eq. T7):
    :math:`K_{open} = K + b_V b_V^T / C_0`, M-normalised (energy convention), ascending."""
    m, _, k = port_matrices(model)
    k_open = k + np.outer(port.coupling, port.coupling) / port.blocked_capacitance
    w2, z = sl.eigh(k_open, m)
    return w2, z
