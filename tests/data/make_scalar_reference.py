"""Make ``scalar_reference.json``: statics and frequencies of random designs by the scalar code.

Run once, at commit 3d070a6 (the last commit with the per-design scalar statics and
dynamics), as ``python tests/data/make_scalar_reference.py``. The batched engine that
replaced that code is tested against this file (``tests/test_batch_reference.py``): it is
the record of what "today's scalar results" were, kept so that the replacement can be
checked against them after the scalar code is gone.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from cellact import designs
from cellact.analysis.modes import analyze_modes
from cellact.dynamics.formulations import linearize
from cellact.errors import CellactError
from cellact.statics.performance import analyze_statics

RNG = np.random.default_rng(20261214)


def log_uniform(lo: float, hi: float) -> float:
    return float(math.exp(RNG.uniform(math.log(lo), math.log(hi))))


def prototype_like() -> list[str]:
    return [
        f'layer2.theta0="{RNG.uniform(3, 30)!r} deg"',
        f'layer2.oblique_link_length="{RNG.uniform(8, 20)!r} mm"',
        f'layer2.k_x="{log_uniform(2, 60)!r} N/mm"',
        f'layer2.k_y="{log_uniform(1, 30)!r} N/mm"',
        f'layer2.flexure.thickness="{RNG.uniform(0.05, 0.3)!r} mm"',
        f'layer2.oblique_link_mass="{log_uniform(0.1, 1.0)!r} g"',
        f'layer2.oblique_link_inertia="{log_uniform(1, 20)!r} g*mm^2"',
        f'layer1.free_displacement="{RNG.uniform(40, 120)!r} um"',
        f'layer1.blocked_force="{RNG.uniform(20, 100)!r} N"',
        f"chain.units={int(RNG.integers(1, 5))}",
    ]


def three_layer_like() -> list[str]:
    return [
        f'layer1.theta0="{RNG.uniform(4, 25)!r} deg"',
        f'layer2.theta0="{RNG.uniform(4, 25)!r} deg"',
        f'layer3.theta0="{RNG.uniform(15, 45)!r} deg"',
        f'layer2.flexure.thickness="{RNG.uniform(0.05, 0.2)!r} mm"',
        f'layer3.k_x="{log_uniform(5, 200)!r} N/mm"',
        f'layer3.k_y="{log_uniform(5, 50)!r} N/mm"',
        f"layer2.units_in_series={int(RNG.integers(1, 7))}",
        f"chain.units={int(RNG.integers(1, 4))}",
    ]


def wing_like() -> list[str]:
    return [
        f'layer2.theta0="{RNG.uniform(4, 20)!r} deg"',
        f'layer2.k_x="{log_uniform(4, 40)!r} N/mm"',
        f'layer2.k_y="{log_uniform(2, 10)!r} N/mm"',
        f'load.wing_mass="{log_uniform(0.1, 2.0)!r} g"',
        f'load.wing_stiffness="{log_uniform(5, 50)!r} N/m"',
        f'load.coupling_mass="{log_uniform(0.2, 3.0)!r} g"',
    ]


def record(base: str, overrides: list[str]) -> dict | None:
    try:
        design = designs.load(base, overrides)
    except CellactError:
        return None
    voltage = float(RNG.uniform(10, 150))
    s = analyze_statics(design, voltage)
    top = s.layers[-1]
    model = linearize(design)
    modes = analyze_modes(model, lowest=min(4, model.ndof))
    return {
        "base": base,
        "overrides": overrides,
        "voltage": voltage,
        "statics": {
            "free_ideal": s.free_displacement.ideal,
            "free_kinematic": s.free_displacement.kinematic,
            "free_compliant": s.free_displacement.compliant,
            "free_compliant_linear": s.free_displacement.compliant_linear,
            "blocked_force": s.blocked_force,
            "stiffness": s.stiffness,
            "rotation": top.rotation,
            "hinge_stress": max(top.hinge_stress.values()),
            "goes_flat": any(layer.goes_flat for layer in s.layers),
            "goes_square": any(layer.goes_square for layer in s.layers),
            "over_yield": any("yield strength" in w for w in s.warnings),
            "energy_density": s.energy_density,
            "specific_energy": s.specific_energy,
            "mass": s.mass,
        },
        "natural_frequencies_hz": modes.natural_frequencies_hz.tolist(),
        "zeros_hz": modes.zeros_hz[:2].tolist(),
    }


def main() -> None:
    rows = []
    makers = {"paper_prototype": prototype_like, "three_layer": three_layer_like,
              "flapping_wing": wing_like}
    for base, make in makers.items():
        count = 0
        while count < 60:
            r = record(base, make())
            if r is not None:
                rows.append(r)
                count += 1
    out = Path(__file__).with_name("scalar_reference.json")
    out.write_text(json.dumps({"commit": "3d070a6", "designs": rows}, indent=1) + "\n")
    print(f"{len(rows)} designs written to {out}")


if __name__ == "__main__":
    main()
