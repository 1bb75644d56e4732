"""Numbers read from text exactly, or refused: the one strict number reader.

Python's ``float()`` accepts ``nan``, ``inf``, ``1_0.0``, non-ASCII digits and rounds an
overflow to infinity without a word, and a fixed-width reader that slices a field cuts a
longer number short. Files and options are read here instead: only the written forms below
are numbers, the result is the correctly rounded double of the text, and anything else
raises :class:`NumberTextError` saying why (the caller adds the file, field and place).

Forms (ASCII digits only; surrounding blanks ignored, none inside):

- decimal (:func:`read_decimal`): ``12``, ``-0.5``, ``.5``, ``5.``, ``1e-3``, ``2.5E+08``;
- Fortran real (:func:`read_fortran_real`), as Nastran and Fortran programs write them:
  a decimal point is required (``7.0``, ``7.``, ``.7E1``), and the exponent may be written
  with ``E`` or ``D`` (``1.0D+3``) or as a bare signed power (``1.0+3`` = 1000,
  ``1.0-3`` = 0.001, ``1.000000000+300``). With ``exponent_required`` (the fields of a
  ``1P,Ew.d`` format) a field without an exponent is refused too: Fortran would scale it by
  the format's ``1P`` factor on input, so its value is not what it appears to be.

Values whose magnitude exceeds the largest double (about 1.8e308) are refused; values below
the smallest subnormal round to zero, as IEEE arithmetic (and Fortran input) does.

:class:`GivenNumber` is a float that remembers its text, so a later range check can quote
the value as the user wrote it (``--mach 2.0000000001``, ``T = 1.+300``) instead of a
re-formatted one; :func:`given` gives that text for any value.
"""
from __future__ import annotations

import math
import re

__all__ = ["NumberTextError", "GivenNumber", "given", "read_decimal", "read_fortran_real"]

_DIGITS = "[0-9]"
_DECIMAL = re.compile(rf"[+-]?(?:{_DIGITS}+\.?{_DIGITS}*|\.{_DIGITS}+)(?:[eE][+-]?{_DIGITS}+)?")
_FORTRAN_MANTISSA = rf"[+-]?(?:{_DIGITS}+\.{_DIGITS}*|\.{_DIGITS}+)"
_FORTRAN_EXPONENT = rf"(?:[eEdD][+-]?{_DIGITS}+|[+-]{_DIGITS}+)"
_FORTRAN = re.compile(rf"({_FORTRAN_MANTISSA})({_FORTRAN_EXPONENT})?")


class NumberTextError(ValueError):
    """The text is not a number of the expected form; ``str()`` is the reason only."""


class GivenNumber(float):
    """A float read from ``text``; arithmetic gives plain floats, ``text`` stays as written."""

    __slots__ = ("text",)

    def __new__(cls, value: float, text: str) -> "GivenNumber":
        number = super().__new__(cls, value)
        number.text = text
        return number

    def __reduce__(self):
        return (GivenNumber, (float(self), self.text))


def given(value) -> str:
    """The text ``value`` was read from (a :class:`GivenNumber`, or any number that carries its
    text in a ``text`` attribute, as the wing reader's do), else its ``repr``-style text."""
    text = getattr(value, "text", None)
    if isinstance(text, str):
        return text
    if isinstance(value, float):
        return repr(value)
    return str(value)


def _finite(value: float, text: str) -> GivenNumber:
    if not math.isfinite(value):
        raise NumberTextError("beyond the range of a double (magnitude above 1.8e308)")
    return GivenNumber(value, text)


def _stripped(text) -> str:
    if not isinstance(text, str):
        raise NumberTextError(f"a {type(text).__name__}, not text")
    stripped = text.strip(" \t")
    if not stripped:
        raise NumberTextError("blank")
    return stripped


def read_decimal(text: str) -> GivenNumber:
    """The double nearest to the decimal number ``text`` (integer, fixed or E notation)."""
    stripped = _stripped(text)
    if not _DECIMAL.fullmatch(stripped):
        raise NumberTextError("not a decimal number (digits, an optional point and exponent, "
                              "e.g. 0.5, 12, 1e-3)")
    return _finite(float(stripped), stripped)


def read_fortran_real(text: str, *, exponent_required: bool = False) -> GivenNumber:
    """The double nearest to the Fortran/Nastran real ``text`` (decimal point required;
    exponent ``E``/``D``/bare sign; required as well when ``exponent_required``)."""
    stripped = _stripped(text)
    match = _FORTRAN.fullmatch(stripped)
    if not match:
        raise NumberTextError("not a real number (a decimal point is required; "
                              "e.g. 7.0, .7E1, 0.7+1, 1.0D+3)")
    mantissa, exponent = match.groups()
    if exponent is None:
        if exponent_required:
            raise NumberTextError("has no exponent: an E-format field without one is scaled "
                                  "by the format's P factor on input, so it is not the number shown")
        return _finite(float(mantissa), stripped)
    if exponent[0] in "eEdD":
        exponent = exponent[1:]
    return _finite(float(f"{mantissa}e{exponent}"), stripped)
