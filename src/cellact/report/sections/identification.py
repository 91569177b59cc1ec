"""Report section: identification from measured data (Sec. IV-B), when data are given."""

from __future__ import annotations

import html

import numpy as np

from cellact.analysis.fit import fit_model
from cellact.analysis.modal_fit import modal_fit
from cellact.analysis.record_checks import check_linear_record
from cellact.measure.frf import estimate_frf
from cellact.measure.readers import read_record
from cellact.measure.records import FRFRecord
from cellact.plots.identify import fit_figure, frf_figure
from cellact.report.builder import Context, Plot, Section
from cellact.report.jsonify import fit_json
from cellact.report.tables import fit_table, hz, records_table

TITLE = "Identification from measurements"


def build(context: Context) -> Section:
    """The measured FRF with coherence, the fitted model over it, the parameter table."""
    section = Section("identification", TITLE)
    data = context.data
    if data is None:
        section.reason = ("no measured data given; cellact report DESIGN --data FILE fits the "
                          "model to a measured record")
        return section
    record = read_record(data.path, data.columns)
    if not isinstance(record, FRFRecord) and not data.insist:
        check_linear_record(context.design, record)
    measured = record if isinstance(record, FRFRecord) else estimate_frf(record, fmin=1.0)
    section.blocks += [f'<p class="warning">{html.escape(w)}</p>' for w in measured.warnings]
    section.blocks.append(records_table([measured]))
    section.blocks.append(
        f"<p>Data: {html.escape(str(data.path))}; {html.escape(measured.estimator)} estimate, "
        f"{len(measured.frequency_hz)} lines from {hz(measured.frequency_hz[0], 3)} to "
        f"{hz(measured.frequency_hz[-1])}. Fitted: {html.escape(', '.join(data.fit))}, by "
        "weighted least squares with the paper's weighting (half a decade above and below "
        "each resonant peak).</p>")
    section.blocks.append(Plot("measured_frf", "Measured frequency response and coherence.",
                               frf_figure(measured)))
    result = fit_model(context.design, measured, list(data.fit))
    modal = modal_fit(measured, max(1, len(result.measured_peaks_hz)),
                      weights=np.maximum(result.weights, 1e-3))
    section.blocks += fit_table(result, modal)
    section.blocks.append(Plot("fit", "Measured and fitted responses; green: the weighted "
                               "bands.", fit_figure(measured, result)))
    section.summary = {**fit_json(result, modal), "used": dict(measured.provenance)}
    section.summary.pop("seconds", None)  # a timing: the report is the same on every run
    return section
