"""Reading one section of a wing mapping: typed fields with messages naming path and value."""
from __future__ import annotations

import difflib
import math
import numbers
import re
from typing import Any, Iterable, Mapping

from solver_core.strict_yaml import DECIMAL_FLOAT, NumberLikeText
from solver_core.wing.errors import WingError, field_message
from solver_core.wing.ranges import RANGES, range_problem

__all__ = ["Section", "real_number"]

#: "2 in", "70 GPa": a number followed by a unit, which belongs in the units section.
_NUMBER_WITH_UNIT = re.compile(r"^\s*[-+]?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][-+]?[0-9]+)?\s*[^\W\d]")


def real_number(value: Any) -> tuple[float | None, str | None]:
    """(the value as a finite float, None) or (None, why it is not one).

    The one number rule of wing files: an int or float (a plain decimal as the file reader
    :mod:`solver_core.strict_yaml` reads them, or a number in a mapping built in code),
    not a bool, not a string — not even one that looks like a number (YAML 1.2 reads a
    quoted number as text, and YAML 1.1 forms like ``1:0`` or ``020`` are numbers the user
    did not write) — finite, and within the range of a float (a 400-digit integer is not).
    """
    if isinstance(value, NumberLikeText):
        return None, value.explain()
    if isinstance(value, str):
        if DECIMAL_FLOAT.match(value.strip()):
            return None, "must be a number, not quoted text (write it without quotes)"
        with_unit = _NUMBER_WITH_UNIT.match(value)
        return None, "must be a number" + (" (units go in the units section)" if with_unit else "")
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        return None, "must be a number"
    try:
        number = float(value)
    except OverflowError:
        return None, "must be a number within the range of a double (|x| < 1.8e308)"
    if not math.isfinite(number):
        return None, "must be finite"
    return number, None


class Section:
    """A mapping at ``path`` of the file ``source``, read field by field.

    Every reader raises :class:`WingError` with ``"<source>: <path>.<key> = <value>: why"``.
    """

    def __init__(self, data: Any, path: str, source: str, allowed: Iterable[str]) -> None:
        self.source = source
        self.path = path
        if not isinstance(data, Mapping):
            self.fail_value(None, data, "must be a mapping of fields")
        self.data = dict(data)
        allowed = tuple(allowed)
        for key in self.data:
            if not isinstance(key, str):
                self.fail_value(None, key, "field names must be strings")
            if key not in allowed:
                close = difflib.get_close_matches(key, allowed, n=1)
                hint = f"; did you mean {close[0]!r}?" if close else ""
                self.fail_value(None, key, f"unknown field{hint} (allowed: {', '.join(allowed)})",
                                as_key=True)
            if self.data[key] is None:
                # no field takes null: an empty `root_condition:` is a value left out by
                # mistake, not a request for the default (which silently replaced it)
                self.fail_value(key, None, "no value given: write one, or leave the field out "
                                           "for its default")

    # --- messages ------------------------------------------------------------------------
    def name(self, key: str | None) -> str:
        if key is None:
            return self.path or "(top level)"
        return f"{self.path}.{key}" if self.path else key

    def fail(self, key: str | None, reason: str) -> None:
        field = self.name(key)
        value = self.data.get(key) if key is not None else None
        absent = key is not None and not self.has(key)
        raise WingError(field_message(self.source, field, value, reason, missing=absent),
                        source=self.source, field=field, value=value)

    def fail_value(self, key: str | None, value: Any, reason: str, *, as_key: bool = False) -> None:
        if as_key:
            field = self.name(str(value))
            raise WingError(field_message(self.source, field, value, reason, missing=True),
                            source=self.source, field=field, value=value)
        field = self.name(key)
        raise WingError(field_message(self.source, field, value, reason),
                        source=self.source, field=field, value=value)

    def missing(self, key: str, reason: str = "required field is missing") -> None:
        field = self.name(key)
        raise WingError(field_message(self.source, field, None, reason, missing=True),
                        source=self.source, field=field)

    # --- readers -------------------------------------------------------------------------
    def has(self, key: str) -> bool:
        return key in self.data and self.data[key] is not None

    def raw(self, key: str, default: Any = ..., *, required_reason: str | None = None) -> Any:
        if not self.has(key):
            if default is ...:
                self.missing(key, required_reason or "required field is missing")
            return default
        return self.data[key]

    def number(self, key: str, default: Any = ...) -> float:
        """A finite real number (int or float in the file)."""
        if not self.has(key) and default is not ...:
            return default
        number, why = real_number(self.raw(key))
        if why is not None:
            self.fail(key, why)
        return number

    def check(self, key: str, ok: bool, reason: str) -> None:
        if not ok:
            self.fail(key, reason)

    def in_range(self, key: str, si_value: float, *, field: str | None = None,
                 converted: bool = False) -> float:
        """Check ``si_value`` (the field ``key`` in SI) against the range of ``field``
        (default: this field's path) in :data:`solver_core.wing.ranges.RANGES`; the message
        names the value as written and, when units were ``converted``, its SI value."""
        field = field or self.name(key)
        why = range_problem(field, si_value)
        if why is not None:
            unit = RANGES[field].unit
            here = f" (here {si_value:.4g} {unit})" if converted and unit else ""
            self.fail(key, why + here)
        return si_value

    def integer(self, key: str, low: int, high: int) -> int:
        value = self.raw(key)
        if isinstance(value, NumberLikeText):
            self.fail(key, value.explain())
        if isinstance(value, bool) or not isinstance(value, numbers.Integral):
            self.fail(key, "must be an integer")
        self.check(key, low <= value <= high, f"must be in [{low}, {high}]")
        return int(value)

    def choice(self, key: str, options: Iterable[str], default: Any = ...) -> str:
        options = tuple(options)
        value = self.raw(key, default)
        if not isinstance(value, str) or value not in options:
            self.fail_value(key, value, f"must be one of {', '.join(options)}")
        return value

    def text(self, key: str) -> str:
        value = self.raw(key)
        if not isinstance(value, str) or not value.strip():
            self.fail(key, "must be a non-empty string")
        return value.strip()

    def section(self, key: str, allowed: Iterable[str]) -> "Section":
        value = self.raw(key)
        return Section(value, self.name(key), self.source, allowed)
