"""Chapter 10 packets, read with pychapter10 and checked before anything is decoded.

pychapter10 parses each packet (header, secondary header, channel-specific data word,
messages); this module frames the byte stream into packets and refuses damage that
pychapter10's own file walker would skip over in silence (``chapter10.C10`` seeks one byte
on and tries again after a bad header): a wrong sync pattern, a header checksum that does
not match, a data checksum that does not match (pychapter10 does not check it), a length
that is not possible, and a packet cut short by the end of the data. Each is a
:class:`Ch10Error` naming the byte offset of the packet, so a caller can keep what came
before the damage.
"""
from __future__ import annotations

import io
import os
from dataclasses import dataclass
from typing import BinaryIO, Iterator

import numpy as np

from solver_core.errors import InputError

__all__ = ["Ch10Error", "RawPacket", "iter_packets", "check_packet", "parse_packet", "open_recording", "SYNC", "HEADER_BYTES",
           "SECONDARY_BYTES", "MAX_PACKET_BYTES", "PACKET_TYPES"]

SYNC = 0xEB25
HEADER_BYTES = 24
SECONDARY_BYTES = 12
#: IRIG 106 limits a packet to 512 KiB, but a TMATS setup record may be larger.
MAX_PACKET_BYTES = 134_217_728
#: The packet types the decoder reads (others are counted and skipped).
PACKET_TYPES = {0x01: "TMATS setup record", 0x11: "time", 0x19: "MIL-STD-1553",
                0x21: "analog", 0x38: "ARINC 429"}


class Ch10Error(InputError):
    """Damaged or foreign Chapter 10 data; ``offset`` is the packet's byte offset."""

    def __init__(self, message: str, offset: int):
        super().__init__(message)
        self.offset = offset


@dataclass(frozen=True)
class RawPacket:
    """One whole packet's bytes, where it started in the stream, and its header fields."""

    offset: int
    data: bytes
    channel_id: int
    data_type: int
    rtc: int


def _header_fields(header: bytes) -> tuple[int, int, int, int, int]:
    """(sync, channel_id, packet_length, data_type, flags) of a 24-byte header."""
    sync, channel, length = int.from_bytes(header[0:2], "little"), \
        int.from_bytes(header[2:4], "little"), int.from_bytes(header[4:8], "little")
    return sync, channel, length, header[15], header[14]


def _check_header(header: bytes, offset: int, where: str) -> int:
    """The packet length of a header that is whole and sums right, else Ch10Error."""
    sync, _, length, _, flags = _header_fields(header)
    if sync != SYNC:
        if offset == 0:
            raise Ch10Error(f"{where}: not a Chapter 10 file: byte 0 holds 0x{sync:04X}, "
                            f"not the sync pattern 0x{SYNC:04X}", offset)
        raise Ch10Error(f"{where}: byte offset {offset}: sync pattern 0x{sync:04X}, expected "
                        f"0x{SYNC:04X} (damaged data)", offset)
    words = np.frombuffer(header, dtype="<u2")
    if int(words[:11].sum()) & 0xFFFF != int(words[11]):
        raise Ch10Error(f"{where}: byte offset {offset}: header checksum 0x{int(words[11]):04X} "
                        f"does not match the header (0x{int(words[:11].sum()) & 0xFFFF:04X})",
                        offset)
    header_len = HEADER_BYTES + (SECONDARY_BYTES if flags & 0x80 else 0)
    if length < header_len + 4 or length % 4 or length > MAX_PACKET_BYTES:
        raise Ch10Error(f"{where}: byte offset {offset}: packet length {length} is not "
                        f"possible (a multiple of 4, {header_len + 4} to {MAX_PACKET_BYTES})",
                        offset)
    return length


def _check_body(packet: bytes, offset: int, where: str) -> None:
    """Data length within the packet, and the data checksum where the header has one."""
    flags = packet[14]
    header_len = HEADER_BYTES + (SECONDARY_BYTES if flags & 0x80 else 0)
    if flags & 0x80:
        secondary = packet[HEADER_BYTES:HEADER_BYTES + SECONDARY_BYTES]
        if _sum16(secondary[:10]) != int.from_bytes(secondary[10:12], "little"):
            raise Ch10Error(f"{where}: byte offset {offset}: secondary header checksum does not "
                            "match the secondary header", offset)
    data_length = int.from_bytes(packet[8:12], "little")
    kind = flags & 0x3
    width = (0, 1, 2, 4)[kind]
    if header_len + data_length + width > len(packet):
        raise Ch10Error(f"{where}: byte offset {offset}: data length {data_length} does not fit "
                        f"in the packet's {len(packet)} bytes", offset)
    if not kind:
        return
    body = packet[header_len:len(packet) - width]
    unit = ("<u1", "<u2", "<u4")[kind - 1]
    if len(body) % width:
        raise Ch10Error(f"{where}: byte offset {offset}: packet body of {len(body)} bytes "
                        f"cannot carry a {8 * width}-bit data checksum", offset)
    mask = (1 << (8 * width)) - 1
    computed = int(np.frombuffer(body, dtype=unit).sum(dtype=np.uint64)) & mask
    stored = int.from_bytes(packet[len(packet) - width:], "little")
    if computed != stored:
        raise Ch10Error(f"{where}: byte offset {offset}: data checksum 0x{stored:0{2 * width}X} "
                        f"does not match the data (0x{computed:0{2 * width}X})", offset)


def iter_packets(stream: BinaryIO, where: str, start: int = 0) -> Iterator[RawPacket]:
    """Whole, checked packets of a byte stream, in order; raises :class:`Ch10Error` at the
    first damaged one (after yielding every packet before it). ``where`` names the source
    in messages; ``start`` is the stream's first byte offset."""
    offset = start
    while True:
        header = stream.read(HEADER_BYTES)
        if not header:
            return
        if len(header) < HEADER_BYTES:
            raise Ch10Error(f"{where}: byte offset {offset}: truncated packet: {len(header)} "
                            f"bytes of a {HEADER_BYTES}-byte header before the end", offset)
        length = _check_header(header, offset, where)
        rest = stream.read(length - HEADER_BYTES)
        if len(rest) < length - HEADER_BYTES:
            raise Ch10Error(f"{where}: byte offset {offset}: truncated packet: the header gives "
                            f"{length} bytes, the data ends after {HEADER_BYTES + len(rest)}",
                            offset)
        packet = header + rest
        _check_body(packet, offset, where)
        _, channel, _, data_type, _ = _header_fields(header)
        yield RawPacket(offset, packet, channel, data_type,
                        int.from_bytes(header[16:22], "little"))
        offset += length


def check_packet(data: bytes, where: str, offset: int = 0) -> RawPacket:
    """One packet given whole (e.g. reassembled from UDP), checked as :func:`iter_packets`."""
    packets = list(iter_packets(io.BytesIO(data), where, offset))
    if len(packets) != 1:
        raise Ch10Error(f"{where}: {len(packets)} packets where one was expected", offset)
    return packets[0]


def parse_packet(raw: RawPacket, where: str):
    """The packet as pychapter10's object of its type (``chapter10.c10.TYPES``), or None for
    a type pychapter10 does not know. Raises :class:`Ch10Error` — never another exception —
    if pychapter10 cannot read it.

    A secondary header (its checksum checked by :func:`iter_packets`) is taken out before
    pychapter10 sees the packet: pychapter10 1.1.19 reads it twice and then runs out of
    body (measured). Times here come from the relative time counter, not from it."""
    from chapter10 import TYPES, Packet
    from chapter10.util import Buffer

    handler = TYPES.get(raw.data_type)
    if handler is None:
        return None
    data = raw.data
    header = Packet.FORMAT.unpack(data[:HEADER_BYTES])
    if header["secondary_header"]:
        header.update(secondary_header=0, packet_length=header["packet_length"] - SECONDARY_BYTES)
        header["header_checksum"] = _sum16(Packet.FORMAT.pack(header)[:HEADER_BYTES - 2])
        data = data[:HEADER_BYTES] + data[HEADER_BYTES + SECONDARY_BYTES:]
    buffer = Buffer(io.BytesIO(data))
    buffer.read(HEADER_BYTES)
    try:
        return handler(buffer, **header)
    except Exception as exc:    # cbitstruct's TypeError, pychapter10's InvalidPacket, EOFError...
        why = str(exc) or "its body ends too soon"
        raise Ch10Error(f"{where}: byte offset {raw.offset}: packet type 0x{raw.data_type:02X} "
                        f"on channel {raw.channel_id} cannot be read: {type(exc).__name__}: "
                        f"{why}", raw.offset) from None


def _sum16(data: bytes) -> int:
    return int(np.frombuffer(data, dtype="<u2").sum()) & 0xFFFF


def open_recording(path: str | os.PathLike) -> BinaryIO:
    """The file ``path`` opened for reading (buffered), after the input-path checks."""
    from solver_core.input_paths import check_input

    check_input(path, label="Chapter 10 file")
    return open(path, "rb", buffering=1 << 20)
