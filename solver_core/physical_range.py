"""The physical range of an input value, in SI: one record for every range an input is
checked against (the wing file's fields in :mod:`.wing.ranges`, the Nastran deck's in
:mod:`.structure.bdf_cards`), so that both say a range the same way.

A range is there to refuse numbers that are valid floats but no wing or material: they were
computed with and gave answers that looked like results (issue 15).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["PhysicalRange"]


@dataclass(frozen=True)
class PhysicalRange:
    """``low`` <= value <= ``high`` in SI ``unit`` ("" for a ratio); ``open_high`` makes it
    ``low`` <= value < ``high``; ``zero_allowed`` admits 0 as well (a plate's thickness is 0
    at a bevelled edge, or 1 µm to 1 m). ``why`` says where the bounds come from."""

    low: float
    high: float
    unit: str
    why: str
    open_high: bool = False
    zero_allowed: bool = False

    def __post_init__(self):
        if not (math.isfinite(self.low) and math.isfinite(self.high) and self.low < self.high):
            raise ValueError(f"range low = {self.low!r}, high = {self.high!r}: need finite "
                             "low < high")

    def contains(self, value: float) -> bool:
        """Whether ``value`` (SI) lies in the range; NaN never does."""
        if self.zero_allowed and value == 0.0:
            return True
        if self.open_high:
            return self.low <= value < self.high
        return self.low <= value <= self.high

    def text(self) -> str:
        """The range as an error message says it: "[0.001, 100] m", "0 or [1e-06, 1] m",
        "[0.0001, 0.5)"."""
        close = ")" if self.open_high else "]"
        unit = f" {self.unit}" if self.unit else ""
        zero = "0 or " if self.zero_allowed else ""
        return f"{zero}[{self.low:g}, {self.high:g}{close}{unit}"
