r"""The stack's hysteresis and creep: a Prandtl–Ishlinskii operator, as a design value.

The stack's free displacement is a weighted sum of play operators of the voltage,

.. math:: y(t) = \sum_{i=0}^{n-1} w_i\, F_{r_i}[V](t), \qquad 0 = r_0 < r_1 < \dots,

with a logarithmic creep term of :math:`\gamma` per decade of time after ``creep_time``
(the operator itself is :mod:`cellact.dynamics.hysteresis`; docs/hysteresis.md). The
force source sees the effective voltage :math:`y/\beta`, so everything downstream of the
stack is unchanged.
"""

from __future__ import annotations

from dataclasses import dataclass

from cellact.design.fields import check_fields, number, quantities, quantity
from cellact.errors import DesignError
from cellact.units import format_quantity

__all__ = ["StackHysteresis", "MAX_THRESHOLDS", "MAX_CREEP", "MIN_LINEAR_SHARE"]

#: Most play operators of one model (``fit-hysteresis --thresholds`` fits at most 64): every
#: simulated sample updates each of them, and a step run holds (samples x operators) arrays.
MAX_THRESHOLDS = 256
#: Smallest w_0 over the sum of the weights (as ``fit-hysteresis`` fits): the inverse's
#: first weight is 1/w_0, so a smaller one makes it amplify the error by more than 1e9.
MIN_LINEAR_SHARE = 1e-9
#: Largest creep per decade: piezoceramic stacks creep 1-2 % of their stroke per decade of
#: time, a few percent at most; 1 (100 % per decade) is no creep law but a typing error.
MAX_CREEP = 1.0


@dataclass(frozen=True)
class StackHysteresis:
    """A Prandtl–Ishlinskii model of one stack: play-operator thresholds and weights.

    Parameters
    ----------
    thresholds : tuple of float
        r_i in V, the first 0, strictly increasing.
    weights : tuple of float
        w_i in m/V, one per threshold. The model is invertible when w_0 > 0 and every
        partial sum w_0 + ... + w_i is positive; both are checked.
    creep : float
        γ, the creep per decade of time (0: none).
    creep_time : float
        t_0 in s, the time after which creep is counted.
    """

    thresholds: tuple[float, ...] = quantities("voltage", "play-operator thresholds r_i, "
                                               "from 0 V, increasing", "r_i",
                                               check="nonnegative")
    weights: tuple[float, ...] = quantities("displacement_per_volt", "weight w_i of each "
                                            "play operator", "w_i", check=None)
    creep: float = number("logarithmic creep per decade of time (default 0)", "γ", default=0.0)
    creep_time: float = quantity("time", "time from which creep is counted (default 0.1 s)",
                                 "t_0", default=0.1)

    def __post_init__(self) -> None:
        check_fields(self)
        r, w = self.thresholds, self.weights
        if len(r) > MAX_THRESHOLDS:
            raise DesignError(f"thresholds: {len(r)} values; expected at most {MAX_THRESHOLDS} "
                              "play operators")
        if not self.creep < MAX_CREEP:
            raise DesignError(f"creep = {self.creep!r}: expected a creep per decade of time "
                              f"below {MAX_CREEP:g} (stacks creep 0.01-0.02 per decade)")
        if len(w) != len(r):
            raise DesignError(f"weights: {len(w)} values; expected one for each of the "
                              f"{len(r)} thresholds")
        if r[0] != 0.0:
            raise DesignError(f"thresholds[0] = {format_quantity(r[0], 'voltage')}: expected "
                              f"0 V (the first operator is the linear part)")
        for i in range(1, len(r)):
            if r[i] <= r[i - 1]:
                raise DesignError(f"thresholds[{i}] = {format_quantity(r[i], 'voltage')}: "
                                  f"expected more than thresholds[{i - 1}] = "
                                  f"{format_quantity(r[i - 1], 'voltage')}")
        total = 0.0
        for i, weight in enumerate(w):
            total += weight
            if total <= 0.0:
                raise DesignError(
                    f"weights[{i}]: the sum of weights[0..{i}] is "
                    f"{format_quantity(total, 'displacement_per_volt')}; expected more than "
                    f"zero for every prefix, or the model has no inverse")
        if not w[0] > MIN_LINEAR_SHARE * total:
            raise DesignError(
                f"weights[0] = {format_quantity(w[0], 'displacement_per_volt')}: below "
                f"{MIN_LINEAR_SHARE:g} of the sum of the weights "
                f"({format_quantity(total, 'displacement_per_volt')}); expected a linear "
                "weight w_0 the inverse can divide by (its gain is 1/w_0)")
