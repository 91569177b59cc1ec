"""Values the paper (and the papers it builds on) states, with where each is stated.

These are reference values for comparison tables only; no model reads them.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["REFERENCES", "PaperValue", "PaperModes", "PaperFlapping", "PROTOTYPE_STATICS",
           "PROTOTYPE_MODES", "FLAPPING"]


#: What a design can say it is a model of (its ``reference`` key), with what that means.
#: Paper-versus-model comparisons are shown only for a design that names one of these.
REFERENCES: dict[str, str] = {
    "paper-prototype": "the second-layer prototype of Secord, Ueda and Asada (Sec. IV, Table I)",
    "paper-flapping-wing": "the prototype driving the flapping-wing test system of Secord, Ueda "
                           "and Asada (Sec. V)",
}


@dataclass(frozen=True)
class PaperValue:
    """A printed value: what it is, its SI value, its kind (for units), and its source."""

    key: str
    label: str
    value: float
    kind: str
    source: str


#: Static figures of the prototype of Sec. IV-A and its family.
PROTOTYPE_STATICS: tuple[PaperValue, ...] = (
    PaperValue("input_stroke", "first-layer stroke into the rhombus (6 x 80 µm)", 480e-6,
               "small_length", "Sec. IV-A"),
    PaperValue("free_displacement_designed", "free displacement, designed", 3.08e-3, "length",
               "Sec. IV-A"),
    PaperValue("free_displacement_measured", "free displacement, measured", 2.49e-3, "length",
               "Sec. IV-A"),
    PaperValue("strain_designed", "effective strain, designed", 0.237, "fraction", "Sec. IV-A"),
    PaperValue("strain_measured", "effective strain, measured", 0.20, "fraction", "Sec. IV-A"),
    PaperValue("blocked_force", "blocking force (nested prototype)", 1.7, "force",
               "Ueda, Secord, Asada, IEEE/ASME TMech 2010"),
    PaperValue("mass", "mass (nested prototype)", 15e-3, "mass",
               "Ueda, Secord, Asada, IEEE/ASME TMech 2010"),
    PaperValue("length", "body length along the output axis", 13e-3, "length", "Sec. IV-A"),
)


@dataclass(frozen=True)
class PaperModes:
    """The paper's natural frequencies and zero of the prototype, Hz (Sec. IV-B)."""

    theory_modes: tuple[float, float] = (49.3, 219.0)
    theory_zero: float = 134.7
    measured_modes: tuple[float, float] = (61.1, 303.0)
    measured_zero: float = 84.1
    source: str = "Sec. IV-B"


#: Frequencies of ΔR4/F0 for the prototype.
PROTOTYPE_MODES = PaperModes()


@dataclass(frozen=True)
class PaperFlapping:
    """First-mode frequencies of the flapping system for m_w halved, nominal and doubled
    (Sec. V-B, Figs. 10-11), Hz; the paper's half mass is 0.22 g."""

    wing_masses: tuple[float, float, float] = (0.22e-3, 0.45e-3, 0.9e-3)
    theory: tuple[float, float, float] = (43.1, 32.8, 23.5)
    measured: tuple[float, float, float] = (41.0, 32.0, 25.0)
    source: str = "Sec. V-B"


#: The resonance-tuning experiment.
FLAPPING = PaperFlapping()
