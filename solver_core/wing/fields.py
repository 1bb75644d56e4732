"""Reading one section of a wing mapping: typed fields with messages naming path and value."""
from __future__ import annotations

import difflib
import math
import numbers
import re
from typing import Any, Iterable, Mapping

from solver_core.wing.errors import WingError, field_message

__all__ = ["Section"]

# PyYAML follows YAML 1.1, where "9.2418e6" and "71e9" (exponent without a sign, or no
# decimal point) are strings, not floats; such strings are read as the numbers they are
# in YAML 1.2 and to every reader of the file.
_YAML12_NUMBER = re.compile(r"^[-+]?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][-+]?[0-9]+)?$")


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
        value = self.raw(key)
        if isinstance(value, str) and _YAML12_NUMBER.match(value.strip()):
            value = float(value)
        if isinstance(value, bool) or not isinstance(value, numbers.Real):
            hint = " (units go in the units section)" if isinstance(value, str) else ""
            self.fail(key, f"must be a number{hint}")
        if not math.isfinite(value):
            self.fail(key, "must be finite")
        return float(value)

    def check(self, key: str, ok: bool, reason: str) -> None:
        if not ok:
            self.fail(key, reason)

    def integer(self, key: str, low: int, high: int) -> int:
        value = self.raw(key)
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
