"""ARINC 429 words as a Chapter 10 ARINC-429 packet (type 0x38) carries them, decoded in bulk.

The 32-bit data word holds ARINC bit n in bit n-1 (IRIG 106 Ch. 10, ARINC-429 data
format): bits 0-7 label, 8-9 SDI, 10-28 data, 29-30 SSM, 31 parity. ARINC 429 sends the
label's most significant bit first (ARINC bit 1), so bits 0-7 hold the octal label
bit-reversed. Parity is odd over all 32 bits.

BNR (binary, two's complement): the sign in ARINC bit 29 (bit 28 here) and N significant
bits below it; LSB = range / 2**N; bits under the significant ones are pad. SSM for BNR:
00 failure warning, 01 no computed data, 10 functional test, 11 normal operation.
BCD: up to five digits in ARINC bits 27-29 (3 bits, the most significant digit), 23-26,
19-22, 15-18, 11-14; SSM 00 plus, 11 minus, 01 no computed data, 10 functional test.

Why not the ``arinc429`` package (0.1.7, measured 2026-12-21): its BNR decoder ignores the
sign bit (label 213, 11 bits above bit 18, 0.25 degC: +56.5 round-trips through its own
Encoder and Decoder, -56.5 comes back as 967.5), it checks no parity, and it gives the SSM
no meaning — each of which turns a word that must be refused into a wrong number.
"""
from __future__ import annotations

import numpy as np

__all__ = ["reverse_label", "label_of", "sdi_of", "ssm_of", "parity_ok", "bnr_values",
           "bcd_values", "word_label", "word_parity_ok", "word_bnr", "word_bcd",
           "SSM_BNR_NORMAL", "SSM_REASONS_BNR", "SSM_REASONS_BCD"]

SSM_BNR_NORMAL = 0b11
#: SSM values that give no number, with the reason counted (BNR).
SSM_REASONS_BNR = {0b00: "failure warning", 0b01: "no computed data", 0b10: "functional test"}
#: BCD: 00 (plus) and 11 (minus) carry a value.
SSM_REASONS_BCD = {0b01: "no computed data", 0b10: "functional test"}

_REVERSED = np.array([int(f"{i:08b}"[::-1], 2) for i in range(256)], dtype=np.uint32)


def reverse_label(low_byte: int) -> int:
    """The octal label's value from a data word's low byte (its bits reversed)."""
    return int(_REVERSED[low_byte & 0xFF])


def label_of(words: np.ndarray) -> np.ndarray:
    """Label values (0-255, i.e. octal 000-377) of the data words."""
    return _REVERSED[np.asarray(words, dtype=np.uint32) & 0xFF]


def sdi_of(words: np.ndarray) -> np.ndarray:
    return (np.asarray(words, dtype=np.uint32) >> 8) & 0x3


def ssm_of(words: np.ndarray) -> np.ndarray:
    return (np.asarray(words, dtype=np.uint32) >> 29) & 0x3


def parity_ok(words: np.ndarray) -> np.ndarray:
    """True where the word has odd parity over its 32 bits."""
    w = np.asarray(words, dtype=np.uint32).copy()
    # popcount by the SWAR reduction; only its lowest bit (odd/even) is used
    w = w - ((w >> 1) & 0x55555555)
    w = (w & 0x33333333) + ((w >> 2) & 0x33333333)
    w = (w + (w >> 4)) & 0x0F0F0F0F
    count = (w * np.uint32(0x01010101)) >> 24
    return (count & 1) == 1


def bnr_values(words: np.ndarray, significant_bits: int, range_: float) -> np.ndarray:
    """BNR values (map unit) of the data words: the sign bit and ``significant_bits`` below
    it read as a two's complement integer, times range / 2**significant_bits."""
    n = int(significant_bits)
    w = np.asarray(words, dtype=np.uint32)
    field = ((w >> (28 - n)) & ((1 << (n + 1)) - 1)).astype(np.int64)
    signed = np.where(field >= (1 << n), field - (1 << (n + 1)), field)
    return signed * (float(range_) / 2 ** n)


def bcd_values(words: np.ndarray, digits: int, resolution: float) -> tuple[np.ndarray, np.ndarray]:
    """(values, ok) of BCD words: the ``digits`` most significant digits as an integer times
    ``resolution``, negative where the SSM says minus; ``ok`` is False where a digit is not
    0-9 (such a word gives no value)."""
    w = np.asarray(words, dtype=np.uint32)
    # (shift, width) of the five digits, most significant first
    layout = ((26, 3), (22, 4), (18, 4), (14, 4), (10, 4))[:int(digits)]
    total = np.zeros(w.shape, dtype=np.int64)
    ok = np.ones(w.shape, dtype=bool)
    for shift, width in layout:
        d = ((w >> shift) & ((1 << width) - 1)).astype(np.int64)
        ok &= d <= 9
        total = total * 10 + d
    sign = np.where(ssm_of(w) == 0b11, -1.0, 1.0)
    return total * float(resolution) * sign, ok


# -- one word at a time: the decoder's path (a packet holds a handful of words, and numpy's
# per-call cost is ten times the arithmetic); the array functions above are its reference,
# and a test holds the two equal on every bit pattern of a label

def word_label(word: int) -> int:
    """The label value of one data word."""
    return int(_REVERSED[word & 0xFF])


def word_parity_ok(word: int) -> bool:
    """True when the word has odd parity over its 32 bits."""
    return word.bit_count() & 1 == 1


def word_bnr(word: int, significant_bits: int, range_: float) -> float:
    """The BNR value of one word, as :func:`bnr_values`."""
    n = significant_bits
    field = (word >> (28 - n)) & ((1 << (n + 1)) - 1)
    if field >= 1 << n:
        field -= 1 << (n + 1)
    return field * (range_ / 2 ** n)


def word_bcd(word: int, digits: int, resolution: float) -> float | None:
    """The BCD value of one word (None for a digit above 9), as :func:`bcd_values`."""
    total = 0
    for shift, width in ((26, 3), (22, 4), (18, 4), (14, 4), (10, 4))[:digits]:
        d = (word >> shift) & ((1 << width) - 1)
        if d > 9:
            return None
        total = total * 10 + d
    return total * resolution * (-1.0 if (word >> 29) & 0x3 == 0b11 else 1.0)
