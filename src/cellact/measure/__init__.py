"""Measured data: time records and frequency responses, read from CSV, TDMS, LVM and UFF.

Submodules (imported where used, so that ``import cellact.measure`` is cheap): ``records``
(:class:`~cellact.measure.records.TimeRecord` and :class:`~cellact.measure.records.FRFRecord`,
in SI, checked where they are made), ``readers`` (:func:`~cellact.measure.readers.read_record`:
columns by name, units from the header or the options), ``frf`` (H1/H2 estimates with Welch
averaging and coherence, :func:`~cellact.measure.frf.estimate_frf`).
"""

__all__ = ["records", "readers", "frf"]
