"""The resonance-tuning study of Sec. V-B: the flapping system with its wing mass changed."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from cellact.analysis.frequency import FrequencyResponse, frequency_response
from cellact.analysis.modes import analyze_modes
from cellact.design.chain import Design
from cellact.design.load import FlappingWingLoad
from cellact.design.paths import with_values
from cellact.dynamics.formulations import linearize
from cellact.errors import ModelError

__all__ = ["WingMassStudy", "wing_mass_study"]


@dataclass(frozen=True)
class WingMassStudy:
    """Natural frequencies (Hz) per wing mass and formulation, and the responses."""

    wing_masses: NDArray[np.float64]
    frequencies: dict[str, NDArray[np.float64]]  # formulation -> (nmasses, nmodes)
    response: FrequencyResponse  # derived, output (the wing coupling) over voltage


def wing_mass_study(design: Design, wing_masses: Sequence[float],
                    frequency_hz: NDArray[np.float64]) -> WingMassStudy:
    """Modes by each formulation and the derived frequency response, for each wing mass."""
    if not isinstance(design.load, FlappingWingLoad):
        raise ModelError("the wing-mass study needs a flapping_wing load")
    variants = [with_values(design, {"load.wing_mass": m}) for m in wing_masses]
    freqs: dict[str, NDArray[np.float64]] = {}
    for name in ("derived", "paper"):
        try:
            freqs[name] = np.array([analyze_modes(linearize(d, name)).natural_frequencies_hz
                                    for d in variants])
        except ModelError:
            continue
    response = frequency_response([linearize(d) for d in variants], frequency_hz)
    return WingMassStudy(np.asarray(wing_masses, dtype=float), freqs, response)
