r"""Linear models: M, C, K, input and output maps, state space.

Every formulation returns a :class:`LinearModel` obeying

.. math:: M\ddot z + C\dot z + K z = \sum_k b_k u_k, \qquad y = c\,z,

in its own coordinates z (``coordinates``), with ``to_paper`` mapping z to the
paper's :math:`q = [\varphi_1, y_{p1}, \dots]`. The constant factor between M, K and the
energies is the formulation's ``convention``: ``"energy"`` means
:math:`T = \tfrac12 \dot z^T M \dot z`; ``"paper"`` means :math:`T^* = \dot q^T m\,\dot q` as
printed in eq. (10),
whose right-hand side carries the matching ½. Frequencies, zeros and transfer
functions do not depend on the convention; only the matrices do.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sps
from numpy.typing import NDArray

from cellact.dynamics.damping import MODAL_ALL_LIMIT, ModalDamping
from cellact.errors import ModelError

__all__ = ["LinearModel", "StateSpaceArrays", "INPUTS"]

Array = NDArray[np.float64]

#: Inputs every model offers, with their units.
INPUTS = {"voltage": "V", "force": "N"}
_OUTPUT = re.compile(r"^(output|load|load_\d+|phi_(\d+)|y_p(\d+)|stroke_(\d+))$")


@dataclass(frozen=True)
class StateSpaceArrays:
    """x' = A x + B u, y = C x + D u, with x = [z, ż]."""

    A: Array
    B: Array
    C: Array
    D: Array
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]


@dataclass(frozen=True)
class LinearModel:
    r"""A linearised actuator model.

    Attributes
    ----------
    formulation : str
        ``"derived"`` or ``"paper"``.
    convention : str
        ``"energy"`` or ``"paper"`` (see the module docstring).
    units : int
        N, units in the chain.
    coordinates : tuple of str
        Names of z.
    mass, stiffness : scipy.sparse matrix
        M, K, (n, n).
    sparse_damping : scipy.sparse matrix
        C_s, (n, n): viscous dashpots, Rayleigh's αM + βK and the load's dampers.
    modal_damping : ModalDamping or None
        The low-rank modal term
        :math:`C_m = M\Phi_K\,\mathrm{diag}(2\zeta\omega_k) \Phi_K^T M`
        (:mod:`cellact.dynamics.damping`): complete for small models,
        deferred for long chains (the analyses build the modes their band needs). The
        total C = C_s + C_m is :attr:`damping`.
    force_input : ndarray
        b for the force source f0 (per newton), (n,).
    force_per_volt : float
        Signed f0 per volt: the voltage input is ``force_per_volt * force_input``.
    output_rows : dict
        Output name -> c, (n,), for the outputs the formulation defines.
    to_paper : scipy.sparse matrix
        z -> q = [φ_1, y_p1, ...], (2N, n).
    stroke_gain : float
        d(stroke of a unit)/dφ at the operating point, 2 l1 cos(θ0 + φ), m/rad.
    operating_point : dict
        ``bias_voltage`` (V) and ``phi`` (rad, every unit).
    cell : (ndarray, ndarray) or None
        For a chain of identical units with a free top: one unit's mass and stiffness,
        (3, 3) each, in u = (Y_i, Y_{i+1}, y_pi). It lets the modes be found in closed form
        (:mod:`cellact.analysis.modes`).
    """

    formulation: str
    convention: str
    units: int
    coordinates: tuple[str, ...]
    mass: sps.spmatrix
    stiffness: sps.spmatrix
    sparse_damping: sps.spmatrix
    force_input: Array
    force_per_volt: float
    output_rows: dict[str, Array] = field(default_factory=dict)
    to_paper: sps.spmatrix | None = None
    stroke_gain: float = 1.0
    operating_point: dict[str, float] = field(default_factory=dict)
    cell: tuple[Array, Array] | None = None
    modal_damping: ModalDamping | None = None

    @property
    def damping(self) -> sps.spmatrix:
        """The whole C = C_s + C_m, sparse (n, n); the modal part dense, so only for models of
        up to :data:`~cellact.dynamics.damping.MODAL_ALL_LIMIT` coordinates.

        Raises
        ------
        ModelError
            For a longer model with modal damping, whose C would need n² memory: use
            ``sparse_damping`` and ``modal_damping`` (as the analyses do).
        """
        modal = self.modal_damping
        if modal is None:
            return self.sparse_damping
        if self.ndof > MODAL_ALL_LIMIT:
            raise ModelError(f"the modal damping of a {self.ndof}-coordinate model is kept as "
                             f"a low-rank modal term; its dense C (more than "
                             f"{MODAL_ALL_LIMIT} coordinates) is not formed")
        return (self.sparse_damping + sps.csr_matrix(modal.dense())).tocsr()

    @property
    def energy_factor(self) -> float:
        """True kinetic energy over ½ żᵀ M ż: 1 for ``energy``, 2 for ``paper``."""
        return 2.0 if self.convention == "paper" else 1.0

    @property
    def ndof(self) -> int:
        """Number of coordinates n."""
        return len(self.coordinates)

    def input_vector(self, name: str) -> Array:
        """b of an input: ``voltage`` (per volt) or ``force`` (per newton of f0)."""
        if name == "force":
            return self.force_input
        if name == "voltage":
            return self.force_per_volt * self.force_input
        raise ModelError(f"input {name!r}: expected one of {', '.join(INPUTS)}")

    def output_vector(self, name: str) -> Array:
        """c of an output: ``output`` (Δr4 at the top), ``phi_I``, ``y_pI``, ``stroke_I``;
        with a load, ``load`` (its attachment, lever x Δr4) and ``load_J`` (the J-th mass of
        its chain, absolute: for the flapping wing, ``load_1`` is the wing)."""
        m = _OUTPUT.match(name)
        if not m:
            raise ModelError(f"output {name!r}: expected output, phi_I, y_pI or stroke_I "
                             f"with I from 1 to {self.units}, or load / load_J with a load")
        if name.startswith("load"):
            if name not in self.output_rows:
                raise ModelError(f"output {name!r}: the design has no such load coordinate "
                                 f"(outputs: {', '.join(self.output_rows)})")
            return self.output_rows[name]
        index = next((int(g) for g in m.groups()[1:] if g is not None), None)
        if index is not None and not 1 <= index <= self.units:
            raise ModelError(f"output {name!r}: unit {index} does not exist; the chain has "
                             f"{self.units} unit(s)")
        if name in self.output_rows:
            return self.output_rows[name]
        return self._derived_output(m.group(1), index)

    def _derived_output(self, kind: str, index: int | None) -> Array:
        assert self.to_paper is not None and index is not None
        row = 2 * (index - 1) + (1 if kind.startswith("y_p") else 0)
        c = np.asarray(self.to_paper.getrow(row).todense()).ravel()
        return self.stroke_gain * c if kind.startswith("stroke") else c

    def dense(self) -> tuple[Array, Array, Array]:
        """(M, C, K) as dense arrays."""
        return tuple(np.asarray(x.todense()) for x in (self.mass, self.damping,  # type: ignore
                                                         self.stiffness))

    def state_space(self, inputs: tuple[str, ...] = ("voltage",),
                    outputs: tuple[str, ...] = ("output",)) -> StateSpaceArrays:
        """Dense first-order form with x = [z, ż]."""
        m, c, k = self.dense()
        n = self.ndof
        b = np.column_stack([self.input_vector(u) for u in inputs])
        cout = np.vstack([self.output_vector(y) for y in outputs])
        m_inv_k = np.linalg.solve(m, k)
        m_inv_c = np.linalg.solve(m, c)
        a = np.block([[np.zeros((n, n)), np.eye(n)], [-m_inv_k, -m_inv_c]])
        bb = np.vstack([np.zeros((n, len(inputs))), np.linalg.solve(m, b)])
        cc = np.hstack([cout, np.zeros((len(outputs), n))])
        return StateSpaceArrays(a, bb, cc, np.zeros((len(outputs), len(inputs))),
                                tuple(inputs), tuple(outputs))

    def to_control(self, inputs: tuple[str, ...] = ("voltage",),
                   outputs: tuple[str, ...] = ("output",)):  # noqa: ANN201
        """The model as a ``control.StateSpace``."""
        import control

        ss = self.state_space(inputs, outputs)
        return control.ss(ss.A, ss.B, ss.C, ss.D, inputs=list(inputs), outputs=list(outputs))

    def to_scipy(self, inputs: tuple[str, ...] = ("voltage",),
                 outputs: tuple[str, ...] = ("output",)):  # noqa: ANN201
        """The model as a ``scipy.signal.StateSpace``."""
        from scipy.signal import StateSpace

        ss = self.state_space(inputs, outputs)
        return StateSpace(ss.A, ss.B, ss.C, ss.D)
