"""Whether a time record can be fitted by the linear model (cellact.analysis.record_checks)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cellact import designs
from cellact.analysis.excitation import drive_signal
from cellact.analysis.record_checks import check_linear_record, flat_stroke
from cellact.analysis.simulate import simulate
from cellact.errors import DataError
from cellact.measure.records import TimeRecord


def test_flat_stroke_hand_worked():
    # one unit: 2 l1 sin θ0 = 2 × 12.9 mm × sin 8° = 3.5907 mm; five in series: 5 times that
    assert flat_stroke(designs.paper_prototype()) == pytest.approx(
        2 * 12.9e-3 * math.sin(math.radians(8)), rel=1e-12)
    assert flat_stroke(designs.muscle_chain()) == pytest.approx(
        5 * flat_stroke(designs.paper_prototype()), rel=1e-12)


def test_snap_through_is_refused_and_the_linear_range_is_not():
    """The paper's 0-50 V chirp at 1 % damping snaps the prototype through (the nonlinear
    model passes flat); the default drive, inside the linear range, is accepted."""
    design = designs.paper_prototype()
    snapped = simulate(design, drive_signal(design, "experiment", 0.5).signal, 0.5, 4000.0,
                       linear=False)
    record = TimeRecord(snapped.time, snapped.voltage, snapped.nonlinear["output"] + 0.4e-3,
                        "snap.csv", output_name="displacement")
    with pytest.raises(DataError, match="shows snap-through") as info:
        check_linear_record(design, record)
    assert "'displacement' moves" in str(info.value) and "3.59 mm" in str(info.value)
    calm = simulate(design, drive_signal(design, "chirp", 0.3).signal, 0.3, 4000.0,
                    linear=False)
    check_linear_record(design, TimeRecord(calm.time, calm.voltage,
                                           calm.nonlinear["output"] + 0.4e-3, "calm.csv"))
    assert np.max(np.abs(calm.nonlinear["output"])) < flat_stroke(design)
