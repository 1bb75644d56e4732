"""Hostile values and byte-level damage shared by the fuzz generators (hypothesis strategies).

- :func:`number_texts`: texts where a number is expected, each with what it is: ``bad``
  (not a finite number in any reading: NaN, infinities, overflow, words, empty) or
  ``odd`` (a number in some reading but not in another: ``1_000``, ``0x10``, ``1e3`` in
  YAML 1.1, non-ASCII digits; no rule is assumed about them) or ``number`` (a plain
  finite decimal, e.g. a huge or tiny one).
- :func:`damaged`: a byte string truncated, bit-flipped, with bytes inserted, invalid
  UTF-8, NULs, CRLF line ends or a line repeated.
"""
from __future__ import annotations

from hypothesis import strategies as st

__all__ = ["BAD_NUMBER_TEXTS", "ODD_NUMBER_TEXTS", "EXTREME_NUMBER_TEXTS", "number_texts",
           "damaged", "float_text", "argument_numbers"]

#: not a finite number whichever way it is read
BAD_NUMBER_TEXTS = ("nan", "NaN", ".nan", "-nan", "inf", "-inf", "Infinity", ".inf", "-.inf",
                    "1e309", "-1e309", "1.0e+999", "9" * 400 + ".0", "", " ", "abc", "2 in",
                    "1.2.3", "1e", "--1", "0..5", "1,5", "one", "#", "None", "nul", "1e-400x")
#: numbers in one reading and not in another (YAML 1.1 vs 1.2, Python vs strict decimal)
ODD_NUMBER_TEXTS = ("1_000", "0x10", "0o17", "1e3", "+.5", "5.", ".5", "1E+2", "٣.٥", "１２",
                    "1e-05", "+1", "0b101", "10:30", "1" * 5000, "0.1e1", "-0")
#: plain finite decimals at the edges of float64
EXTREME_NUMBER_TEXTS = ("0", "0.0", "-0.0", "1e-320", "5e-324", "2.2250738585072014e-308",
                        "1e-300", "1e300", "1.7976931348623157e308", "-1e308", "4.9e-324",
                        "1e-30", "1e30", "-1", "-1e-9", "123456789012345678901234567890")


@st.composite
def number_texts(draw):
    """(text, class) with class "bad", "odd" or "number"."""
    which = draw(st.sampled_from(("bad", "bad", "odd", "number", "float")))
    if which == "bad":
        return draw(st.sampled_from(BAD_NUMBER_TEXTS)), "bad"
    if which == "odd":
        return draw(st.sampled_from(ODD_NUMBER_TEXTS)), "odd"
    if which == "number":
        return draw(st.sampled_from(EXTREME_NUMBER_TEXTS)), "number"
    value = draw(st.floats(allow_nan=False, allow_infinity=False, width=64))
    return float_text(value), "number"


def float_text(value: float) -> str:
    """A plain decimal text of ``value`` that reads back exactly (``repr``, with a point)."""
    text = repr(float(value))
    if "e" in text and "." not in text.split("e")[0]:
        mantissa, exponent = text.split("e")
        text = f"{mantissa}.0e{exponent}"
    return text


def argument_numbers():
    """Texts for a numeric command-line option: hostile ones, extremes and plain floats."""
    return st.one_of(st.sampled_from(BAD_NUMBER_TEXTS + ODD_NUMBER_TEXTS + EXTREME_NUMBER_TEXTS),
                     st.floats(allow_nan=False, allow_infinity=False).map(float_text))


@st.composite
def damaged(draw, data: bytes) -> tuple[bytes, str]:
    """(``data`` damaged one way, what was done)."""
    how = draw(st.sampled_from(("truncate", "flip", "insert", "utf8", "nul", "crlf", "repeat_line",
                                "delete_span", "empty", "bom")))
    n = len(data)
    if how == "empty":
        return b"", "emptied"
    if how == "bom":
        return b"\xef\xbb\xbf" + data, "UTF-8 byte-order mark put first"
    if n == 0:
        return b"\x00", "a NUL as the whole file"
    at = draw(st.integers(0, n - 1))
    if how == "truncate":
        return data[:at], f"truncated at byte {at} of {n}"
    if how == "flip":
        bit = draw(st.integers(0, 7))
        out = bytearray(data)
        out[at] ^= 1 << bit
        return bytes(out), f"bit {bit} of byte {at} flipped"
    if how == "insert":
        junk = draw(st.binary(min_size=1, max_size=12))
        return data[:at] + junk + data[at:], f"{junk!r} inserted at byte {at}"
    if how == "utf8":
        return data[:at] + b"\xff\xfe\xc3" + data[at:], f"invalid UTF-8 inserted at byte {at}"
    if how == "nul":
        return data[:at] + b"\x00" + data[at:], f"NUL inserted at byte {at}"
    if how == "crlf":
        return data.replace(b"\n", b"\r\n"), "CRLF line ends"
    if how == "delete_span":
        length = draw(st.integers(1, max(1, min(200, n - at))))
        return data[:at] + data[at + length:], f"bytes {at}..{at + length} deleted"
    lines = data.split(b"\n")
    i = draw(st.integers(0, len(lines) - 1))
    times = draw(st.sampled_from((2, 3, 50)))
    return b"\n".join(lines[:i] + [lines[i]] * times + lines[i + 1:]), f"line {i + 1} repeated {times} times"
