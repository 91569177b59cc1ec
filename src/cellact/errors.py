"""The error family of cellact.

Every error a user can cause is one of these. Each is also a builtin type
(``ValueError`` or ``OSError``) so callers that do not know cellact can still
catch it. Messages name the field, the value and what was expected, in one
line, so that the command line can print them as they are.
"""

from __future__ import annotations

__all__ = [
    "CellactError",
    "DesignError",
    "DesignFileError",
    "ModelError",
    "DataError",
    "BackendError",
]


class CellactError(Exception):
    """Base class of every error cellact raises on purpose."""


class DesignError(ValueError, CellactError):
    """A design value is wrong: bad dimension, out of range, unknown or missing key."""


class DesignFileError(OSError, CellactError):
    """A design file cannot be read or is not valid TOML."""


class ModelError(ValueError, CellactError):
    """A model was asked for something its inputs cannot give."""


class DataError(ValueError, CellactError):
    """Measured data cannot be used: unreadable, NaN, uneven time, clipped, too short."""


class BackendError(OSError, CellactError):
    """Where a batch runs or is stored cannot be used: a scheduler that cannot be reached,
    an output path that exists and is not an earlier result, a missing output folder."""
