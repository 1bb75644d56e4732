"""The IRIG 106 Chapter 10 UDP transfer format 1: datagrams back into whole packets.

Every datagram starts with a little-endian 32-bit word: bits 3-0 the format (1), bits 7-4
the message type (0: one or more whole Chapter 10 packets follow; 1: a segment of one
packet follows), bits 31-8 a 24-bit datagram sequence number. A segment's header goes on
with the channel ID (16 bits), the channel's packet sequence number (8 bits), 8 reserved
bits and the segment's byte offset within the packet (32 bits).

:class:`UdpReassembler` counts what it cannot use instead of guessing: datagrams lost
(gaps in the sequence number), segments that do not continue the packet being put
together (its remainder is dropped), datagrams that come late or twice (behind the
sequence number expected: dropped), and datagrams of another format.
"""
from __future__ import annotations

from collections import Counter

__all__ = ["UdpReassembler", "UdpTransferError", "FORMAT_1"]

FORMAT_1 = 1
_SEQ_MODULUS = 1 << 24


class UdpTransferError(ValueError):
    """A datagram that is not IRIG 106 UDP transfer format 1 (the message says why)."""


class UdpReassembler:
    """Datagrams in (:meth:`datagram`), byte strings of whole packets out."""

    def __init__(self):
        self.expected_seq: int | None = None
        self.lost = 0
        self.late = 0
        self.problems: Counter = Counter()
        self.datagrams = 0
        self._partial: dict[int, tuple[int, bytearray]] = {}

    def datagram(self, data: bytes) -> list[bytes]:
        """Whole packets completed by this datagram (one byte string may hold several).
        Raises :class:`UdpTransferError` for a datagram of another format or too short."""
        if len(data) < 4:
            raise UdpTransferError(f"datagram of {len(data)} bytes: shorter than the 4-byte "
                                   "transfer header")
        word = int.from_bytes(data[:4], "little")
        fmt, kind, seq = word & 0xF, (word >> 4) & 0xF, word >> 8
        if fmt != FORMAT_1:
            raise UdpTransferError(f"UDP transfer format {fmt}: only format 1 is read")
        self.datagrams += 1
        if self.expected_seq is not None and seq != self.expected_seq:
            ahead = (seq - self.expected_seq) % _SEQ_MODULUS
            if ahead >= _SEQ_MODULUS // 2:
                # behind the expected number: late or a duplicate. Dropped, so that nothing is
                # published twice or out of order (and counted, not taken for 16 million lost)
                self.late += 1
                return []
            self.lost += ahead
        self.expected_seq = (seq + 1) % _SEQ_MODULUS
        if kind == 0:
            return [bytes(data[4:])] if len(data) > 4 else []
        if kind != 1:
            raise UdpTransferError(f"UDP transfer message type {kind}: format 1 knows 0 (whole "
                                   "packets) and 1 (segment)")
        if len(data) < 12:
            raise UdpTransferError(f"segment datagram of {len(data)} bytes: shorter than its "
                                   "12-byte header")
        channel = int.from_bytes(data[4:6], "little")
        channel_seq = data[6]
        offset = int.from_bytes(data[8:12], "little")
        segment = data[12:]
        held = self._partial.get(channel)
        if offset == 0:
            if held is not None:
                self.problems["segmented packet left incomplete"] += 1
            held = (channel_seq, bytearray(segment))
        elif held is None or held[0] != channel_seq or len(held[1]) != offset:
            self.problems["segment out of order (packet dropped)"] += 1
            self._partial.pop(channel, None)
            return []
        else:
            held[1].extend(segment)
        self._partial[channel] = held
        buffer = held[1]
        if len(buffer) >= 8:
            length = int.from_bytes(buffer[4:8], "little")
            if len(buffer) >= length:
                del self._partial[channel]
                return [bytes(buffer)]
        return []
