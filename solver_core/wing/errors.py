"""The error type of wing definitions and the one-line message format it uses."""
from __future__ import annotations

import math
from typing import Any

from solver_core.errors import InputError
from solver_core.strict_yaml import as_written

__all__ = ["WingError", "format_value", "field_message", "require"]


class WingError(InputError):
    """A wing definition (file, mapping or constructor argument) is invalid.

    The message is one line naming the source, the field path and the value, e.g.
    ``wings/x.yaml: planform.leading_edge_sweep_deg = 95: must be in [0, 80] deg (...)``.
    ``source``, ``field`` and ``value`` are kept as attributes for tools; ``field`` is
    ``None`` for errors that concern the whole file (not YAML, empty, unreadable).
    """

    def __init__(self, message: str, *, source: str = "", field: str | None = None,
                 value: Any = None) -> None:
        super().__init__(message)
        self.source = source
        self.field = field
        self.value = value


def format_value(value: Any) -> str:
    """Short, unambiguous rendering of a user value for an error message: a number or
    number-like text read from a file as it was written there (``16.0``, ``9.2418e6``,
    ``1:0``), other numbers and strings by their repr."""
    text = as_written(value)
    if text is not None:
        return text if len(text) <= 60 else text[:57] + "..."
    if value is None:
        return "null"                       # a wing file is YAML: say it in its words
    if isinstance(value, bool):
        return repr(value)
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isfinite(value) and value == int(value) and abs(value) < 1e15:
            return str(int(value))
        return repr(value)
    if isinstance(value, str):
        return repr(value)
    if isinstance(value, dict):
        return "a mapping"
    if isinstance(value, (list, tuple)):
        if len(value) <= 6 and all(isinstance(v, (int, float, str)) for v in value):
            return repr(value) if isinstance(value, tuple) else \
                "[" + ", ".join(format_value(v) for v in value) + "]"
        if len(value) <= 6 and all(isinstance(v, (list, tuple)) and len(v) <= 6 and
                                   all(isinstance(u, (int, float, str)) for u in v)
                                   for v in value):
            # short lists of short lists (root patches [[start, end], ...]) in full
            return "[" + ", ".join("[" + ", ".join(format_value(u) for u in v) + "]"
                                   for v in value) + "]"
        return f"a list of {len(value)} item{'s' if len(value) != 1 else ''}"
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def field_message(source: str, field: str, value: Any, reason: str, *,
                  missing: bool = False) -> str:
    """``"<source>: <field> = <value>: <reason>"`` (or ``"<source>: <field>: <reason>"``)."""
    prefix = f"{source}: " if source else ""
    if missing:
        return f"{prefix}{field}: {reason}"
    return f"{prefix}{field} = {format_value(value)}: {reason}"


def require(ok: bool, field: str, value: Any, reason: str, source: str = "") -> None:
    """Raise :class:`WingError` naming ``field`` and ``value`` unless ``ok``."""
    if not ok:
        raise WingError(field_message(source, field, value, reason),
                        source=source, field=field, value=value)
