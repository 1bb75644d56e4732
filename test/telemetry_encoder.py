"""An IRIG 106 Chapter 10 encoder for the tests, written from the standards' bit layouts.

It must stay independent of the decoder (``solver_core.telemetry``): it neither imports nor
copies it, so a misreading of a standard shows up as a disagreement between the two. The
bit layouts it follows:

- ARINC 429 words (ARINC 429 part 1) as a Chapter 10 ARINC-429 data word: a little-endian
  uint32 holding ARINC bit n in bit n-1. Bits 0-7 label, 8-9 SDI, 10-28 data, 29-30 SSM,
  31 parity (odd). ARINC sends the label's most significant bit first (ARINC bit 1), so
  the label sits bit-reversed in bits 0-7: octal 205 = 0b10000101 -> 0b10100001.
- BNR data: two's complement, the sign in ARINC bit 29 (bit 28 here), the N significant
  bits just below it (bits 27 .. 28-N), unused bits below them zero; LSB = range / 2**N.
- BCD data: five digits, the most significant one 3 bits wide in ARINC bits 27-29, then
  4-bit digits in 23-26, 19-22, 15-18 and 11-14; SSM 00 plus, 11 minus.
- MIL-STD-1553 command word (RT address 15-11, T/R 10 with 1 = transmit, subaddress 9-5,
  word count 4-0 with 32 sent as 0), status word (RT address 15-11) and 16-bit data words.
- Chapter 10 packets through pychapter10's packet classes (``bytes(packet)``).
- The UDP transfer header of IRIG 106 Chapter 10 (Ethernet data publishing), format 1.

Times are relative time counter (RTC) counts of 10 MHz (0.1 us) unless a name says
otherwise.
"""
from __future__ import annotations

import struct
from datetime import datetime
from typing import Iterable, Sequence

import numpy as np

__all__ = [
    "RTC_HZ", "SSM_FAILURE_WARNING", "SSM_NO_COMPUTED_DATA", "SSM_FUNCTIONAL_TEST", "SSM_NORMAL",
    "SSM_BCD_PLUS", "SSM_BCD_MINUS", "TYPE_TMATS", "TYPE_TIME", "TYPE_MS1553", "TYPE_ANALOG",
    "TYPE_ARINC429", "ARINC_LOW_SPEED_GAP",
    "label_bits", "with_parity", "arinc429_word", "bnr_lsb", "bnr_count", "bnr_word", "bcd_word",
    "command_word", "status_word", "data_word_count", "data_word",
    "Recorder", "udp_datagrams",
]

#: The relative time counter's rate (Hz): one count is 0.1 us.
RTC_HZ = 10_000_000
RTC_MASK = (1 << 48) - 1

# SSM of BNR words (ARINC 429 part 1, 2.1.5.2)
SSM_FAILURE_WARNING = 0b00
SSM_NO_COMPUTED_DATA = 0b01
SSM_FUNCTIONAL_TEST = 0b10
SSM_NORMAL = 0b11
# SSM of BCD words: the sign
SSM_BCD_PLUS = 0b00
SSM_BCD_MINUS = 0b11

# Chapter 10 data types
TYPE_TMATS = 0x01
TYPE_TIME = 0x11
TYPE_MS1553 = 0x19
TYPE_ANALOG = 0x21
TYPE_ARINC429 = 0x38

#: Gap (0.1 us) from one low-speed ARINC word's start to the next one's when the bus is
#: busy: 32 bits + the 4-bit minimum gap at 12.5 kbit/s = 2.88 ms.
ARINC_LOW_SPEED_GAP = 28_800


# ---------------------------------------------------------------- ARINC 429

def label_bits(label: str | int) -> int:
    """The low byte (bits 0-7) of a word with this label: ``label`` is octal (a string such
    as ``"205"``, or an int whose octal digits are the label, 0o205), bit-reversed because
    ARINC sends the label's most significant bit first."""
    value = int(label, 8) if isinstance(label, str) else int(label)
    if not 0 <= value <= 0o377:
        raise ValueError(f"label {label!r}: not an 8-bit octal label")
    return int(f"{value:08b}"[::-1], 2)


def with_parity(word: int, parity_ok: bool = True) -> int:
    """``word`` with bit 31 set so the word has an odd number of ones (``parity_ok``) or
    an even number (a deliberately wrong parity)."""
    low = word & 0x7FFF_FFFF
    odd_without = bin(low).count("1") % 2 == 1
    bit = 0 if odd_without else 1
    if not parity_ok:
        bit ^= 1
    return low | (bit << 31)


def arinc429_word(label: str | int, data: int, ssm: int, *, sdi: int = 0,
                  parity_ok: bool = True) -> int:
    """A 32-bit word (ARINC bit n in bit n-1): ``data`` is the 19-bit field of ARINC bits
    11-29 (bits 10-28 here), ``ssm`` 2 bits, ``sdi`` 2 bits."""
    if not 0 <= data < (1 << 19):
        raise ValueError(f"data field {data:#x}: more than 19 bits")
    if not 0 <= ssm <= 3 or not 0 <= sdi <= 3:
        raise ValueError(f"ssm {ssm} / sdi {sdi}: 2-bit fields")
    word = label_bits(label) | (sdi << 8) | (data << 10) | (ssm << 29)
    return with_parity(word, parity_ok)


def bnr_lsb(significant_bits: int, range_: float) -> float:
    """The value of one count of a BNR word: ``range_`` / 2**``significant_bits`` (in
    the quantity's unit; ``range_`` is the weight of the sign bit)."""
    return range_ / 2 ** significant_bits


def bnr_count(value: float, significant_bits: int, range_: float) -> int:
    """The signed count ``round(value / LSB)`` (Python's round: half to even); ValueError
    for a value outside [-range, range - LSB], which the word cannot hold."""
    if not 1 <= significant_bits <= 18:
        raise ValueError(f"{significant_bits} significant bits: a BNR word has 1 to 18")
    lsb = bnr_lsb(significant_bits, range_)
    if not -range_ <= value <= range_ - lsb:
        raise ValueError(f"value {value}: outside [-{range_}, {range_ - lsb}]")
    return round(value / lsb)


def bnr_word(label: str | int, value: float, significant_bits: int, range_: float, *,
             ssm: int = SSM_NORMAL, sdi: int = 0, parity_ok: bool = True) -> int:
    """A BNR word carrying ``value`` (in the label's unit) with ``significant_bits`` bits
    below the sign bit and ``range_`` the sign bit's weight."""
    count = bnr_count(value, significant_bits, range_)
    field = count & ((1 << (significant_bits + 1)) - 1)   # sign + N bits, two's complement
    data = field << (18 - significant_bits)              # sign at ARINC bit 29 = field bit 18
    return arinc429_word(label, data, ssm, sdi=sdi, parity_ok=parity_ok)


def bcd_word(label: str | int, value: float, resolution: float, *, ssm: int | None = None,
             sdi: int = 0, parity_ok: bool = True) -> int:
    """A five-digit BCD word: ``round(|value| / resolution)`` (0 .. 79 999) in digits, the
    sign in the SSM (00 plus, 11 minus) unless ``ssm`` is given."""
    count = round(abs(value) / resolution)
    if count > 79_999:
        raise ValueError(f"value {value}: {count} counts of {resolution}: more than 79999")
    digits = f"{count:05d}"
    data = 0
    for d in digits:                  # most significant digit first, 4 bits each below it
        data = (data << 4) | int(d)
    if ssm is None:
        ssm = SSM_BCD_MINUS if value < 0 and count else SSM_BCD_PLUS
    return arinc429_word(label, data, ssm, sdi=sdi, parity_ok=parity_ok)


# ---------------------------------------------------------------- MIL-STD-1553

def command_word(rt: int, subaddress: int, word_count: int, transmit: bool) -> int:
    """The 16-bit command word; ``word_count`` 1..32 (32 is sent as 0)."""
    if not 0 <= rt <= 31 or not 0 <= subaddress <= 31 or not 1 <= word_count <= 32:
        raise ValueError(f"rt {rt}, subaddress {subaddress}, word count {word_count}")
    return (rt << 11) | (int(bool(transmit)) << 10) | (subaddress << 5) | (word_count % 32)


def status_word(rt: int) -> int:
    """The 16-bit status word of a terminal with no flag set."""
    if not 0 <= rt <= 31:
        raise ValueError(f"rt {rt}")
    return rt << 11


def data_word_count(value: float, lsb: float, *, signed: bool) -> int:
    """``round(value / lsb)``: 0..65535 unsigned, -32768..32767 signed; ValueError outside."""
    count = round(value / lsb)
    lo, hi = (-(1 << 15), (1 << 15) - 1) if signed else (0, (1 << 16) - 1)
    if not lo <= count <= hi:
        raise ValueError(f"value {value}: {count} counts of {lsb}: outside {lo}..{hi}")
    return count


def data_word(value: float, lsb: float, *, signed: bool) -> int:
    """The 16-bit data word carrying ``value`` (unit of ``lsb``): unsigned, or two's
    complement when ``signed``."""
    return data_word_count(value, lsb, signed=signed) & 0xFFFF


# ---------------------------------------------------------------- Chapter 10 packets

class Recorder:
    """Chapter 10 packets of one recording, in the order they are added.

    Keeps each channel's sequence number (mod 256) and writes every packet with the same
    data type version (``header_version``: 0x07 = RCC 106-15, 0x08 = 106-17). ``rtc`` is
    always the 48-bit relative time counter (0.1 us). ``checksum`` is the header's data
    checksum code: 0 none, 2 16-bit.
    """

    def __init__(self, header_version: int = 0x07):
        self.header_version = header_version
        self.packets: list[bytes] = []
        self._sequence: dict[int, int] = {}

    def _header(self, channel_id: int, data_type: int, rtc: int, checksum: int) -> dict:
        seq = self._sequence.get(channel_id, 0)
        self._sequence[channel_id] = (seq + 1) % 256
        return dict(channel_id=channel_id, data_type=data_type, rtc=rtc & RTC_MASK,
                    sequence_number=seq, header_version=self.header_version,
                    data_checksum=checksum)

    def _add(self, packet) -> bytes:
        raw = bytes(packet)
        self.packets.append(raw)
        return raw

    def tmats(self, text: str, *, rtc: int, version: int, channel_id: int = 0) -> bytes:
        """The setup record (0x01): ASCII TMATS ``text``; ``version`` the CSDW's RCC 106
        release (0x0B = 106-15, 0x0C = 106-17)."""
        from chapter10.computer import ComputerF1

        p = ComputerF1(**self._header(channel_id, TYPE_TMATS, rtc, 0), version=version,
                       format=0, configuration_change=0, data=text.encode("ascii"))
        return self._add(p)

    def time(self, when: datetime, *, rtc: int, date_format: int, channel_id: int = 1,
             time_source: int = 1, time_format: int = 0, irig_source: int = 0) -> bytes:
        """A time packet (0x11, format 1): ``when`` (naive, the recording's time scale,
        10 ms resolution) happened at ``rtc``; ``date_format`` 0 IRIG day (day of year
        only), 1 month and year. Defaults: external time source, IRIG-B."""
        from chapter10.time import TimeF1

        leap = int(when.year % 4 == 0 and (when.year % 100 != 0 or when.year % 400 == 0))
        # date_format must reach the constructor (it chooses the body layout there); the
        # time must be set after it, which replaces a given time with now()
        p = TimeF1(**self._header(channel_id, TYPE_TIME, rtc, 0), date_format=date_format,
                   time_source=time_source, time_format=time_format, leap=leap,
                   irig_source=irig_source)
        p.time = when
        return self._add(p)

    def arinc429(self, words: Sequence[tuple[int, int]], *, rtc: int, channel_id: int,
                 bus: int = 0, high_speed: bool = False, checksum: int = 0) -> bytes:
        """An ARINC 429 packet (0x38): ``words`` are (word, gap_time) with the gap (0.1 us)
        from the previous word's start (0 for the first: it starts at ``rtc``)."""
        from chapter10.arinc429 import ARINC429F0

        p = ARINC429F0(**self._header(channel_id, TYPE_ARINC429, rtc, checksum))
        for word, gap in words:
            if not 0 <= gap < (1 << 20):
                raise ValueError(f"gap time {gap}: a 20-bit field")
            p.append(ARINC429F0.Message(data=struct.pack("<I", word), gap_time=gap, bus=bus,
                                        bus_speed=int(high_speed), parity_error=0,
                                        format_error=0))
        p.count = len(words)    # pychapter10 does not fill it from the messages
        return self._add(p)

    def ms1553(self, messages: Sequence[tuple[int, Sequence[int]]], *, rtc: int,
               channel_id: int, bus: int = 0, gap_time: int = 0, checksum: int = 0) -> bytes:
        """A MIL-STD-1553 packet (0x19, format 1): ``messages`` are (ipts, words) with
        ``words`` the 16-bit bus words in bus order (command, status, data for an RT to BC
        transfer); ``gap_time`` the block's GAP field (0.1 us: GAP1 in the low byte)."""
        from chapter10.ms1553 import MS1553F1

        p = MS1553F1(**self._header(channel_id, TYPE_MS1553, rtc, checksum), time_tag_bits=0)
        for ipts, words in messages:
            data = struct.pack(f"<{len(words)}H", *words)
            p.append(MS1553F1.Message(data=data, ipts=ipts & RTC_MASK, length=len(data),
                                      bus=bus, gap_time=gap_time, le=0, se=0, we=0, me=0,
                                      rt2rt=0, fe=0, timeout=0))
        p.count = len(messages)
        return self._add(p)

    def analog(self, counts: np.ndarray, *, rtc: int, channel_id: int, first_subchannel: int = 1,
               checksum: int = 0) -> bytes:
        """An analog packet (0x21, format 1), packed 16-bit samples, one CSDW for all
        subchannels: ``counts`` (instants, subchannels) int, interleaved per instant."""
        from chapter10.analog import AnalogF1

        counts = np.asarray(counts)
        if counts.ndim != 2:
            raise ValueError("counts: (instants, subchannels)")
        if counts.min() < -(1 << 15) or counts.max() >= (1 << 15):
            raise ValueError("counts: outside the 16-bit two's complement range")
        # the CSDW fields must reach the constructor: AnalogF1 copies them there
        p = AnalogF1(**self._header(channel_id, TYPE_ANALOG, rtc, checksum), mode=0, length=16,
                     subchannel=first_subchannel, subchannel_count=counts.shape[1], same=1,
                     factor=0)
        raw = counts.astype("<i2").tobytes()
        for i in range(0, len(raw), 2):
            p.append(AnalogF1.Message(raw[i:i + 2]))
        return self._add(p)

    def data(self) -> bytes:
        """The recording: every packet, concatenated."""
        return b"".join(self.packets)


# ---------------------------------------------------------------- UDP transfer

def _udp_header(message_type: int, sequence: int) -> bytes:
    return struct.pack("<I", 1 | (message_type << 4) | ((sequence & 0xFFFFFF) << 8))


def udp_datagrams(packets: Iterable[bytes], max_datagram_bytes: int,
                  first_sequence: int = 0) -> list[bytes]:
    """UDP payloads (Chapter 10 UDP transfer header, format 1) carrying ``packets``.

    Whole packets go into type-0 datagrams, as many consecutive ones as fit in
    ``max_datagram_bytes`` with the 4-byte header; a packet that does not fit alone is sent
    as type-1 segments (12-byte header: + channel ID, channel sequence number, reserved,
    segment offset in bytes). The UDP sequence number counts datagrams (mod 2**24) from
    ``first_sequence``.
    """
    if max_datagram_bytes < 16:
        raise ValueError("max_datagram_bytes: too small for a segment header and data")
    out: list[bytes] = []
    seq = first_sequence
    pending: list[bytes] = []

    def flush():
        nonlocal seq, pending
        if pending:
            out.append(_udp_header(0, seq) + b"".join(pending))
            seq += 1
            pending = []

    for raw in packets:
        raw = bytes(raw)
        if 4 + len(raw) <= max_datagram_bytes:
            if 4 + sum(map(len, pending)) + len(raw) > max_datagram_bytes:
                flush()
            pending.append(raw)
            continue
        flush()
        channel_id, = struct.unpack_from("<H", raw, 2)
        channel_seq = raw[13]
        step = max_datagram_bytes - 12
        for offset in range(0, len(raw), step):
            out.append(_udp_header(1, seq) + struct.pack("<HBBI", channel_id, channel_seq, 0, offset)
                       + raw[offset:offset + step])
            seq += 1
    flush()
    return out
