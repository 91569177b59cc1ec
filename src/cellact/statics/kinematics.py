r"""Exact kinematics of one rhombus, with no small-angle approximation.

The rhombus of Fig. 4(a) has its corners (side links 2) at :math:`\pm l_1\cos\theta`
along the input axis and its output link 4 at :math:`2 l_1 \sin\theta` (plus the
constant side-link length) along the output axis, where :math:`\theta` is the
angle of the oblique links from the input axis. An input displacement
:math:`\Delta x` (the corners pushed apart by the units inside, positive for an
expansion) therefore sets

.. math::
    \cos\theta = \cos\theta_0 + \frac{\Delta x}{2 l_1}, \qquad
    \Delta y = 2 l_1 (\sin\theta - \sin\theta_0),

and to first order :math:`\Delta y = -\cot\theta_0\,\Delta x`: the small-angle gain
of Sec. II. An expanding input drives the rhombus towards flat
(:math:`\theta = 0`, reached at :math:`\Delta x = 2 l_1 (1-\cos\theta_0)`); a contracting
input drives it towards square (:math:`\theta = 90°`, at
:math:`\Delta x = -2 l_1\cos\theta_0`). All functions take arrays.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "link_angle",
    "output_displacement",
    "small_angle_output",
    "flat_input_displacement",
    "square_input_displacement",
]


def link_angle(theta0: ArrayLike, oblique_link_length: ArrayLike, input_displacement: ArrayLike
               ) -> NDArray[np.float64]:
    """Angle θ of the oblique links for an input displacement; NaN beyond flat or square."""
    c = np.cos(theta0) + np.asarray(input_displacement, dtype=float) / (
        2 * np.asarray(oblique_link_length))
    with np.errstate(invalid="ignore"):
        return np.where((c <= 1.0) & (c >= 0.0), np.arccos(np.clip(c, 0.0, 1.0)), np.nan)


def output_displacement(theta0: ArrayLike, oblique_link_length: ArrayLike,
                        input_displacement: ArrayLike
                        ) -> NDArray[np.float64]:
    r"""Output displacement :math:`\Delta y = 2 l_1(\sin\theta - \sin\theta_0)`, signed.

    Positive when the output extends. NaN where the input is past flat or square.
    """
    theta = link_angle(theta0, oblique_link_length, input_displacement)
    return 2 * np.asarray(oblique_link_length) * (np.sin(theta) - np.sin(theta0))


def small_angle_output(theta0: ArrayLike, input_displacement: ArrayLike) -> NDArray[np.float64]:
    r"""First-order output :math:`\Delta y = -\cot\theta_0\,\Delta x` (Sec. II)."""
    return -np.asarray(input_displacement, dtype=float) / np.tan(theta0)


def flat_input_displacement(theta0: ArrayLike, oblique_link_length: ArrayLike
                            ) -> NDArray[np.float64]:
    r"""Expanding input at which the rhombus goes flat: :math:`2 l_1 (1-\cos\theta_0)`."""
    return 2 * np.asarray(oblique_link_length) * (1 - np.cos(theta0))


def square_input_displacement(theta0: ArrayLike, oblique_link_length: ArrayLike
                              ) -> NDArray[np.float64]:
    r"""Contracting input (negative) at which the links stand square: :math:`-2 l_1\cos\theta_0`."""
    return -2 * np.asarray(oblique_link_length) * np.cos(theta0)
