"""k_x, k_y and f0/V from the layers inside (docs/dynamics.md, "Lumped elements"), and the
default drives inside the linear range (cellact.analysis.excitation)."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from cellact import designs
from cellact.analysis.excitation import LINEARITY, drive_signal, linear_range, rotation_limit
from cellact.analysis.frequency import frequency_response
from cellact.analysis.simulate import simulate
from cellact.design.file import loads_design
from cellact.dynamics.formulations import linearize
from cellact.statics.lumped import TOLERANCE, disagreements, lumped_elements
from cellact.statics.performance import analyze_statics


def without_lumped_values(name: str) -> str:
    """A built-in design's file with every k_x, k_y and force_per_volt line removed."""
    text = designs.path(name).read_text()
    text = re.sub(r'\nk_[xy] = "[^"]*"', "", text)
    return re.sub(r'\nforce_per_volt = "[^"]*"', "", text)


def test_prototype_derivation_hand_worked():
    # Hand-worked: six lumped units of 69 N / 80 µm = 862.5 N/mm in series inside layer 2
    # give k_in = 143.75 N/mm, so k_x = 287.5 N/mm and f0/V = k_in 480 µm / 150 V.
    d = loads_design(without_lumped_values("paper_prototype"))
    e = lumped_elements(d)
    assert e.inner_stiffness == pytest.approx(862.5e3 / 6, rel=1e-12)
    assert e.k_x == pytest.approx(287.5e3, rel=1e-12)
    assert e.k_y == e.k_x
    assert abs(e.inner_free_displacement) == pytest.approx(480e-6, rel=1e-12)
    assert e.force_per_volt == pytest.approx(143.75e3 * 480e-6 / 150, rel=1e-12)
    assert disagreements(d) == []


@pytest.mark.parametrize("name", designs.names())
def test_dynamic_dc_stroke_is_the_statics_stroke(name):
    """With the derived values the dynamic model's DC stroke equals, to 1e-9, the hand formula
    of a rhombus with rigid links, and the statics' linear stroke to within the links' axial
    compliance (which the dynamic model leaves out): 1e-3 for these designs."""
    d = loads_design(without_lumped_values(name))
    model = linearize(d)
    dc = frequency_response(model, np.array([0.0]), markers=False).response[0, 0].real
    stroke = dc * d.stack.max_voltage
    st = analyze_statics(d)
    statics_stroke = st.output_sign * st.free_displacement.compliant_linear
    assert stroke == pytest.approx(statics_stroke, rel=2e-3)
    # rigid links, by hand: minimise ½K_h φ² + ½k_in(Δx - δ)² with Δx = -2l₁sφ, Δy = 2l₁cφ
    outer, e = d.outermost, lumped_elements(d)
    s, c, l1 = math.sin(outer.theta0), math.cos(outer.theta0), outer.oblique_link_length
    k_h = 4 * (outer.k_a + outer.k_c)
    k_in, delta = e.inner_stiffness, e.inner_free_displacement
    unit = -4 * l1**2 * s * c * k_in * delta / (k_h + 4 * l1**2 * s * s * k_in)
    assert stroke == pytest.approx(d.chain.units * unit, rel=1e-9)


def test_given_values_override_and_warn_with_both_numbers():
    d = designs.paper_prototype()
    e = lumped_elements(d)
    assert (e.k_x, e.k_y, e.force_per_volt) == (12e3, 4.3e3, 0.062)
    words = disagreements(d)
    assert len(words) == 2
    assert words[0].startswith("layer2.k_x = 12 N/mm is 0.0417 x the 287.5 N/mm")
    assert words[1].startswith("drive.force_per_volt = 0.062 N/V is 3.23 x the 0.0192 N/V")
    assert set(words) <= set(analyze_statics(d).warnings)


def test_within_tolerance_no_warning():
    text = without_lumped_values("paper_prototype")
    near = loads_design(text.replace('oblique_link_inertia = "4.3 g*mm^2"',
                                     'oblique_link_inertia = "4.3 g*mm^2"\nk_x = "340 N/mm"'))
    assert 340 / 287.5 - 1 < TOLERANCE and disagreements(near) == []
    far = loads_design(text.replace('oblique_link_inertia = "4.3 g*mm^2"',
                                    'oblique_link_inertia = "4.3 g*mm^2"\nk_x = "350 N/mm"'))
    assert len(disagreements(far)) == 1


def test_rotation_limit_hand_worked():
    # second-order share φ/(2 tan θ0) = ε at φ = 2ε tan θ0
    theta0 = math.radians(8)
    phi = rotation_limit(theta0)
    assert phi == pytest.approx(2 * LINEARITY * math.tan(theta0), rel=1e-15)
    exact = 2 * (math.cos(theta0 + phi) - math.cos(theta0))
    first = -2 * math.sin(theta0) * phi
    assert exact / first - 1 == pytest.approx(LINEARITY, rel=0.05)


def test_default_sine_reaches_the_limit_in_time():
    """Independent check of the frequency-domain level: the linear model's steady sine
    response at the default amplitude, integrated in time, turns unit 1 by φ_lim (to 3 %)."""
    d = designs.paper_prototype()
    model = linearize(d)
    r = linear_range(model, d.outermost.theta0, (40.0, 40.0))
    drive = drive_signal(d, "sine", 3.0, frequency=40.0)
    assert drive.level == pytest.approx(r.sine(), rel=1e-12)
    sim = simulate(d, drive.signal, 3.0, 2000.0, outputs=("phi_1",))
    tail = sim.linear["phi_1"][sim.time > 2.5]
    assert np.max(np.abs(tail)) == pytest.approx(r.rotation_limit, rel=0.03)
    # and the nonlinear model stays within a few per cent of the linear one there
    nl = sim.nonlinear["phi_1"][sim.time > 2.5]
    assert np.max(np.abs(nl)) == pytest.approx(np.max(np.abs(tail)), rel=0.1)


def test_experiment_is_only_by_name():
    d = designs.paper_prototype()
    default = drive_signal(d, "chirp", 1.0)
    assert default.level < 1.0 and "linear range" in default.note
    experiment = drive_signal(d, "experiment", 1.0)
    assert experiment.level == 50.0 and "paper's experiment" in experiment.note
    given = drive_signal(d, "chirp", 1.0, v_max=20.0)
    assert given.level == 20.0 and given.note == "drive: as given"
