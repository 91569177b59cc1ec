r"""What the paper's printed frequencies would require of a single-unit model.

For the 2x2 model of eq. (10) the two natural frequencies fix the sum
:math:`S = \omega_1^2+\omega_2^2 = (k_{11}m_{22} + k_{22}m_{11})/\det m` and the product
:math:`P = \omega_1^2\omega_2^2 = k_{11}k_{22}/\det m`. Holding :math:`m_{12}, m_{22}, k_{22}`
(which the printed zero :math:`\sqrt{k_{22}/m_{22}}` confirms), they give

.. math:: m_{11} = \frac{m_{12}^2 X}{m_{22}X - 1},\quad X = \frac{S - P m_{22}/k_{22}}{k_{22}},
          \qquad k_{11} = \frac{P(m_{11}m_{22} - m_{12}^2)}{k_{22}}.
"""

from __future__ import annotations

import math

from cellact.dynamics.linear import LinearModel
from cellact.errors import ModelError

__all__ = ["required_m11_k11"]


def required_m11_k11(model: LinearModel, f1_hz: float, f2_hz: float) -> tuple[float, float]:
    """(m11, k11) that, with the model's m12, m22, k22, give natural frequencies f1, f2.

    Returned as ratios to the model's own m11 and k11.
    """
    if model.ndof != 2:
        raise ModelError("the paper check needs a single-unit (2x2) model")
    m, k = model.mass.toarray(), model.stiffness.toarray()
    m12, m22, k22 = m[0, 1], m[1, 1], k[1, 1]
    w1, w2 = (2 * math.pi * f1_hz) ** 2, (2 * math.pi * f2_hz) ** 2
    s, p = w1 + w2, w1 * w2
    x = (s - p * m22 / k22) / k22
    m11 = m12**2 * x / (m22 * x - 1)
    k11 = p * (m11 * m22 - m12**2) / k22
    return m11 / m[0, 0], k11 / k[0, 0]
